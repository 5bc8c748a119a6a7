#include "swarmnav/control/obstacle_behaviour.hpp"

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
  // Turn away from the obstacle (SPEC 4.3); only head-on, where both ways are equal, the side decides.
  Vec2 turn = leftOf(velocity / speed);
  const double lean = turn.dot(towards);
  if (lean > 1e-9 || (std::abs(lean) <= 1e-9 && side < 0)) turn = -turn;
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


Vec2 followDirection(const Perception& p, int side, double follow_distance) {
  if (p.obstacles.empty() || side == 0) return Vec2::Zero();
  thread_local std::vector<double> range;
  range.assign(p.rays, 1e300);
  const ObstacleReading* nearest = &p.obstacles[0];
  for (const auto& r : p.obstacles) {
    range[r.ray] = r.distance;
    if (r.distance < nearest->distance) nearest = &r;
  }
  const int step = side > 0 ? 1 : -1;
  for (int s = 1; s < p.rays; ++s) {
    const int k = ((nearest->ray + step * s) % p.rays + p.rays) % p.rays;
    if (range[k] > follow_distance) {
      const double a = 2 * M_PI * k / p.rays;
      return Vec2(std::cos(a), std::sin(a));
    }
  }
  return Vec2::Zero();
}

bool directionFree(const Perception& p, const Vec2& direction, double range) {
  const int k0 = rayTowards(direction, p.rays);
  for (const auto& r : p.obstacles)
    if (r.ray == k0 && r.distance < range) return false;
  return true;
}

ObstacleForces obstacleForce(const std::vector<VirtualObstacle>& obstacles, const Perception& p, int side,
                             bool trapped, const Vec2& to_target_unit, const ControllerParams& params) {
  ObstacleForces f;
  for (const VirtualObstacle& o : obstacles) {
    const Vec2 push_dir = params.cluster_distance == ClusterDistance::Nearest ? o.nearest : o.mean;
    const double push_norm = push_dir.norm();
    if (push_norm > 0) f.potential += potentialForce(push_dir * (o.distance / push_norm), o.distance, params);
    const double around_norm = o.mean.norm();
    if (params.use_perpendicular && !trapped && around_norm > 0)
      f.perpendicular += perpendicularForce(o.mean * (o.distance / around_norm), o.distance, side, to_target_unit,
                                            false, p.vision_radius, params);
    // While wall following the robot steers along the wall itself; F_g would fight the follower.
    if (params.use_gyroscopic && !trapped)
      f.gyroscopic += gyroscopicForce(o.nearest, o.nearest.norm(), p.velocity, p.radius, side, params);
  }
  // Trapped: going round becomes wall following on the remembered side, one wall at a time.
  if (params.use_perpendicular && trapped && !p.obstacles.empty()) {
    // Blend the paper's F_⊥ on the nearest hit (slides along the wall) with the ray follower
    // (turns round a wall's end): the sum hugs straight walls and rounds their ends.
    const ObstacleReading* nearest = &p.obstacles[0];
    for (const auto& r : p.obstacles)
      if (r.distance < nearest->distance) nearest = &r;
    const Vec2 along = side * leftOf(nearest->offset / std::max(nearest->distance, 1e-9));
    const Vec2 way = along + followDirection(p, side, params.follow_distance);
    const double n = way.norm();
    if (n > 1e-9) f.perpendicular = (params.perp_gain / n) * way;
  }
  return f;
}

}  // namespace swarmnav
