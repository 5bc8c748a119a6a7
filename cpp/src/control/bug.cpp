// Bug2 with a ray ring: the m-line, the hit point, boundary following and the leave rule.
#include "swarmnav/control/bug.hpp"

#include <algorithm>
#include <cmath>

#include "swarmnav/control/ray_obstacles.hpp"

namespace swarmnav {
namespace {

constexpr double kGuardSlack = 0.02;  // m the wall guard keeps free

int sideOf(const Vec2& position, const Vec2& start, const Vec2& target) {
  const double c = cross(target - start, position - start);
  return (c > 0.0) - (c < 0.0);
}

}  // namespace

double bugMlineDistance(const Vec2& position, const Vec2& start, const Vec2& target) {
  const Vec2 line = target - start;
  const double len2 = line.squaredNorm();
  if (len2 == 0.0) return (position - start).norm();
  const double t = std::clamp((position - start).dot(line) / len2, 0.0, 1.0);
  return (position - (start + t * line)).norm();
}

bool bugShouldLeave(const Vec2& position, const Vec2& target, const BugMemory& m, int side_now, int side_before,
                    bool way_free, const BugParams& p) {
  const bool crossed = side_before != 0 && side_now != side_before;
  const bool on_line = crossed || bugMlineDistance(position, m.mline_start, target) < p.mline_tolerance;
  const bool closer = (target - position).norm() < m.hit_goal_distance - p.leave_margin;
  return on_line && closer && way_free;
}

Vec2 bugFollowVelocity(const Vec2& hit, double radius, const BugParams& p) {
  const double d = hit.norm();
  const Vec2 n = hit / d;                                              // towards the boundary
  // follow_side +1 turns left, keeping the boundary on the right: the tangent is n turned by +90°.
  const Vec2 tangent = p.follow_side > 0 ? leftOf(n) : Vec2(-leftOf(n));
  const double gap_error = (d - radius) - p.follow_distance;           // > 0: too far, move closer
  const Vec2 dir = tangent + std::clamp(p.follow_gain * gap_error, -1.0, 1.0) * n;
  return dir.normalized() * p.speed;
}

Vec2 bugWallGuard(const Perception& pc, Vec2 force) {
  for (const ObstacleReading& h : pc.obstacles) {
    if (!(h.distance > 0.0)) continue;
    const double gap = h.distance - pc.radius;
    const double limit = std::max(0.0, gap - kGuardSlack) / (2.0 * pc.dt);  // approach speed allowed
    if (limit >= pc.max_speed) continue;
    const Vec2 n = h.offset / h.distance;
    const double approach = (pc.velocity + force * pc.dt).dot(n);
    if (approach > limit) force -= ((approach - limit) / pc.dt) * n;
  }
  return force;
}

BugOutcome bugStep(const Perception& pc, BugMemory& m, const BugParams& p) {
  BugOutcome out;
  if (!m.started) {
    m.started = true;
    m.mline_start = pc.position;
  }
  const Vec2 to_goal = pc.target - pc.position;
  const double goal_distance = to_goal.norm();
  const Vec2 goal_dir = goal_distance > 0.0 ? Vec2(to_goal / goal_distance) : Vec2(0.0, 0.0);
  const double half_width = pc.radius + 0.5 * p.follow_distance;
  const bool way_free = goal_distance == 0.0 ||
                        !pathBlocked(pc.obstacles, goal_dir, std::min(p.hit_distance, goal_distance), half_width);
  const int side = sideOf(pc.position, m.mline_start, pc.target);

  // The nearest hit: the boundary being followed.
  const ObstacleReading* nearest = nullptr;
  for (const ObstacleReading& h : pc.obstacles)
    if (!nearest || h.distance < nearest->distance) nearest = &h;

  if (m.following) {
    if (!nearest || bugShouldLeave(pc.position, pc.target, m, side, m.mline_side, way_free, p)) {
      m.following = false;
      out.left_boundary = nearest != nullptr;
    }
  } else if (!way_free && nearest) {
    m.following = true;  // the hit point
    m.hit_point = pc.position;
    m.hit_goal_distance = goal_distance;
  }
  m.mline_side = side;

  Vec2 desired;
  if (m.following) {
    desired = bugFollowVelocity(nearest->offset, pc.radius, p);
  } else {
    desired = clampNorm(to_goal / p.arrive_time, p.speed);
  }
  out.following = m.following;
  out.tracking = (desired - pc.velocity) / p.relaxation_time;
  for (const NeighbourReading& n : pc.neighbours) {
    if (!(n.distance > 0.0)) continue;
    out.repulsion -= p.repulsion_strength * std::exp((2.0 * pc.radius - n.distance) / p.repulsion_range) *
                     (n.offset / n.distance);
  }
  out.force = bugWallGuard(pc, out.tracking + out.repulsion);
  return out;
}

}  // namespace swarmnav
