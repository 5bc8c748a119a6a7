#include "swarmnav/control/escape_plan.hpp"

#include <algorithm>

#include "swarmnav/control/controller_params.hpp"

namespace swarmnav {

void recordHits(PlanMemory& memory, const Perception& p) {
  for (const auto& r : p.obstacles) memory.map.addHit(p.position + r.offset);
}

namespace {

// Index of the way point nearest to q, and its distance.
std::pair<std::size_t, double> nearestOnPath(const std::vector<Vec2>& path, const Vec2& q) {
  std::size_t best = 0;
  double d = 1e300;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const double e = (path[k] - q).squaredNorm();
    if (e < d) d = e, best = k;
  }
  return {best, std::sqrt(d)};
}

bool pathClosed(const PlanMemory& m, std::size_t from) {
  for (std::size_t k = from + 1; k + 1 < m.path.size(); ++k)
    if (m.map.level(m.path[k]) >= SensedMap::kClosed) return true;
  return false;
}

}  // namespace

Vec2 steerPoint(PlanMemory& m, const Perception& p, double now, const ControllerParams& c) {
  m.blocked = false;
  // Nothing known in the way into the goal disc: go straight (eq. 2 as in the paper).
  const Vec2 to_goal = p.target - p.position;
  const double gd = to_goal.norm();
  const Vec2 rim = gd > 1e-9 ? Vec2(p.target - to_goal * (std::min(0.5 * p.goal_radius, gd) / gd)) : p.target;
  if (m.map.segmentOpen(p.position, rim)) {
    m.path.clear();
    return p.target;
  }
  auto [near, off] = m.path.empty() ? std::pair<std::size_t, double>{0, 1e300} : nearestOnPath(m.path, p.position);
  const bool stale = m.path.empty() || now - m.planned_at > c.replan_interval || off > 2.0 * m.map.cell() + 1.0 ||
                     (m.map.wallCells() != m.planned_walls && pathClosed(m, near));
  if (stale) {
    m.planned_at = now;
    m.planned_walls = m.map.wallCells();
    if (!m.map.plan(p.position, p.target, p.goal_radius, c.plan_margin, m.path)) {
      m.blocked = true;
      return p.target;
    }
    near = 0;
  }
  // The farthest way point within the lookahead that the robot can go straight to.
  double along = 0.0;
  std::size_t last = near;
  for (std::size_t k = near + 1; k < m.path.size(); ++k) {
    along += (m.path[k] - m.path[k - 1]).norm();
    if (along > c.lookahead) break;
    last = k;
  }
  for (std::size_t k = last; k > near; --k)
    if (m.map.segmentOpen(p.position, m.path[k])) return m.path[k];
  return m.path[std::min(near + 1, m.path.size() - 1)];
}

}  // namespace swarmnav
