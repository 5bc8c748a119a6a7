// The fair potential field: attraction with a stop inside the goal, Khatib repulsion, damping.
#include "swarmnav/control/potential_field.hpp"

#include <algorithm>

#include "swarmnav/control/ray_obstacles.hpp"

namespace swarmnav {

double khatibRepulsion(double gap, double gain, double influence, double min_gap) {
  if (gap >= influence) return 0.0;
  const double rho = std::max(gap, min_gap);
  return gain * (1.0 / rho - 1.0 / influence) / (rho * rho);
}

Vec2 fieldAttraction(const Vec2& position, const Vec2& target, double stop_radius, const PotentialFieldParams& p) {
  const Vec2 e = target - position;
  const double d = e.norm();
  if (d <= stop_radius) return Vec2(0.0, 0.0);
  return clampNorm(p.attraction_gain * (1.0 - stop_radius / d) * e, p.attraction_max);
}

PotentialFieldTerms potentialField(const Perception& pc, const PotentialFieldParams& p,
                                   std::vector<ObstacleReading>& walls) {
  PotentialFieldTerms t;
  t.attraction = fieldAttraction(pc.position, pc.target, p.stop_fraction * pc.goal_radius, p);
  nearestHitPerObstacle(pc.obstacles, pc.rays, 2.0 * pc.radius, walls);
  for (const ObstacleReading& h : walls) {
    if (!(h.distance > 0.0)) continue;
    const double mag = khatibRepulsion(h.distance - pc.radius, p.obstacle_gain, p.obstacle_influence, p.min_gap);
    t.obstacles -= mag * (h.offset / h.distance);
  }
  for (const NeighbourReading& n : pc.neighbours) {
    if (!(n.distance > 0.0)) continue;
    const double mag = khatibRepulsion(n.distance - 2.0 * pc.radius, p.robot_gain, p.robot_influence, p.min_gap);
    t.robots -= mag * (n.offset / n.distance);
  }
  t.damping = -p.damping * pc.velocity;
  return t;
}

}  // namespace swarmnav
