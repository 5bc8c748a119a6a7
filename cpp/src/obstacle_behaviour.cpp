#include "swarmnav/obstacle_behaviour.hpp"

#include <algorithm>
#include <cmath>

namespace swarmnav {

Vec2 potentialForce(const Vec2& offset, double distance, const ControllerParams& params) {
  const double n = distance - params.obstacle_safe_distance;
  if (n >= 0.0 || distance <= 0.0) return Vec2::Zero();
  return -phi(n, params.obstacle_phi) * (offset / distance);
}

Vec2 perpendicularForce(const Vec2& offset, double distance, int side, const Vec2& to_target_unit, bool trapped,
                        double vision_radius, const ControllerParams& params) {
  if (side == 0 || distance <= 0.0) return Vec2::Zero();
  const Vec2 towards = offset / distance;
  const double span = std::max(vision_radius - params.obstacle_safe_distance, 1e-6);
  const double ramp = std::clamp((vision_radius - distance) / span, 0.0, 1.0);
  const double blocking = trapped ? 1.0 : std::max(0.0, towards.dot(to_target_unit));
  return (side * params.perp_gain * ramp * blocking) * leftOf(towards);
}

Vec2 gyroscopicForce(const Vec2& offset, double distance, const Vec2& velocity, double radius, int side,
                     const ControllerParams& params) {
  const double speed = velocity.norm();
  if (distance <= 0.0 || speed < 1e-9) return Vec2::Zero();
  const Vec2 towards = offset / distance;
  const double approach = velocity.dot(towards);
  if (approach <= 0.0) return Vec2::Zero();  // moving away: no force
  Vec2 turn = leftOf(velocity / speed);
  if (side < 0 || (side == 0 && turn.dot(towards) > 0)) turn = -turn;
  const double clearance = std::max(distance - radius, 0.05);
  const double magnitude = std::min(params.gyro_gain * approach / clearance, 2 * params.u_max);
  return magnitude * turn;
}

namespace {
int rayTowards(const Vec2& direction, int rays) {
  double a = std::atan2(direction.y(), direction.x());
  if (a < 0) a += 2 * M_PI;
  return static_cast<int>(std::lround(a / (2 * M_PI / rays))) % rays;
}
}  // namespace

int chooseSide(const Perception& p, const Vec2& to_target_unit) {
  if (p.obstacles.empty()) return 0;
  const int rays = p.rays;
  thread_local std::vector<char> hit;
  hit.assign(rays, 0);
  const ObstacleReading* nearest = &p.obstacles[0];
  for (const auto& r : p.obstacles) {
    hit[r.ray] = 1;
    if (r.distance < nearest->distance) nearest = &r;
  }
  const int k0 = rayTowards(to_target_unit, rays);
  if (hit[k0]) {
    // The way is blocked: go round on the side where the obstacle ends sooner.
    int left = rays, right = rays;
    for (int s = 1; s <= rays / 2; ++s)
      if (!hit[(k0 + s) % rays]) { left = s; break; }
    for (int s = 1; s <= rays / 2; ++s)
      if (!hit[((k0 - s) % rays + rays) % rays]) { right = s; break; }
    if (left != right) return left < right ? +1 : -1;
  }
  const double c = cross(nearest->offset, to_target_unit);
  return c >= 0 ? +1 : -1;
}


bool directionFree(const Perception& p, const Vec2& direction) {
  const int k0 = rayTowards(direction, p.rays);
  for (const auto& r : p.obstacles) {
    const int d = std::abs(r.ray - k0);
    if (std::min(d, p.rays - d) <= 0) return false;
  }
  return true;
}

ObstacleForces obstacleForce(const std::vector<VirtualObstacle>& obstacles, const Perception& p, int side,
                             bool trapped, const Vec2& to_target_unit, const ControllerParams& params) {
  ObstacleForces f;
  const VirtualObstacle* closest = nullptr;
  for (const VirtualObstacle& o : obstacles) {
    const Vec2 push_dir = params.cluster_distance == ClusterDistance::Nearest ? o.nearest : o.mean;
    const double push_norm = push_dir.norm();
    if (push_norm > 0) f.potential += potentialForce(push_dir * (o.distance / push_norm), o.distance, params);
    // Going round: the virtual obstacle's own direction; when trapped, the nearest wall (wall following).
    const Vec2& around = trapped ? o.nearest : o.mean;
    const double around_norm = around.norm();
    if (params.use_perpendicular && around_norm > 0)
      f.perpendicular += perpendicularForce(around * (o.distance / around_norm), o.distance, side,
                                            to_target_unit, trapped, p.vision_radius, params);
    if (params.use_gyroscopic)
      f.gyroscopic += gyroscopicForce(o.nearest, o.nearest.norm(), p.velocity, p.radius, side, params);
    if (!closest || o.distance < closest->distance) closest = &o;
  }
  // Trapped: stay with the wall being followed, so that convex corners are rounded, not left.
  if (trapped && closest && closest->distance > params.obstacle_safe_distance) {
    const double gap = std::min(closest->distance - params.obstacle_safe_distance, 1.0);
    f.potential += params.follow_gain * gap * closest->nearest.normalized();
  }
  return f;
}

}  // namespace swarmnav
