// The social force model's terms (Helbing & Molnár 1995; Helbing, Farkas & Vicsek 2000).
#include "swarmnav/control/social_force.hpp"

#include <algorithm>
#include <cmath>

#include "swarmnav/control/ray_obstacles.hpp"

namespace swarmnav {

Vec2 socialRobotForce(const Vec2& offset, const Vec2& relative_velocity, double combined_radius,
                      const Vec2& heading, const SocialForceParams& p) {
  const double d = offset.norm();
  if (!(d > 0.0)) return Vec2(0.0, 0.0);
  const Vec2 n = -offset / d;  // from j to i
  const double overlap = combined_radius - d;
  // Anisotropy: full strength for a neighbour ahead (cos φ = −n·e = 1), λ for one behind.
  const double cos_phi = -n.dot(heading);
  const double w = heading.squaredNorm() > 0.0 ? p.anisotropy + (1.0 - p.anisotropy) * 0.5 * (1.0 + cos_phi) : 1.0;
  Vec2 f = w * p.robot_strength * std::exp(overlap / p.robot_range) * n;
  if (p.body_force && overlap > 0.0) {
    const Vec2 t(-n.y(), n.x());
    f += p.body_stiffness * overlap * n + p.friction_stiffness * overlap * relative_velocity.dot(t) * t;
  }
  return f;
}

Vec2 socialWallForce(const Vec2& offset, const Vec2& velocity, double radius, const SocialForceParams& p) {
  const double d = offset.norm();
  if (!(d > 0.0)) return Vec2(0.0, 0.0);
  const Vec2 n = -offset / d;  // from the wall to the robot
  const double overlap = radius - d;
  Vec2 f = p.wall_strength * std::exp(overlap / p.wall_range) * n;
  if (p.body_force && overlap > 0.0) {
    const Vec2 t(-n.y(), n.x());
    f += p.body_stiffness * overlap * n - p.friction_stiffness * overlap * velocity.dot(t) * t;
  }
  return f;
}

Vec2 socialDesiredVelocity(const Vec2& position, const Vec2& target, const SocialForceParams& p) {
  return clampNorm((target - position) / p.arrive_time, p.desired_speed);
}

SocialForceTerms socialForce(const Perception& pc, const SocialForceParams& p, std::vector<ObstacleReading>& walls) {
  SocialForceTerms out;
  const Vec2 desired = socialDesiredVelocity(pc.position, pc.target, p);
  out.driving = (desired - pc.velocity) / p.relaxation_time;
  const double speed = desired.norm();
  const Vec2 heading = speed > 0.0 ? Vec2(desired / speed) : Vec2(0.0, 0.0);
  for (const NeighbourReading& n : pc.neighbours)
    out.robots += socialRobotForce(n.offset, n.relative_velocity, 2.0 * pc.radius, heading, p);
  nearestHitPerObstacle(pc.obstacles, pc.rays, 2.0 * pc.radius, walls);
  for (const ObstacleReading& h : walls) out.walls += socialWallForce(h.offset, pc.velocity, pc.radius, p);
  return out;
}

}  // namespace swarmnav
