// Monitor: after every step, arrivals, collision onsets (robot–robot, robot–obstacle) and the
// smallest clearances, per robot in parallel, then reduced in robot order so that the log and
// the counters never depend on the thread count. checkStart: the same overlap test before the run
// (the one start-overlap check: the loader asks it too).
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "engine/world_impl.hpp"

namespace swarmnav {
namespace {

/// Shapes closer than this (m) touch rather than overlap at the start: a layout of robots spaced
/// exactly two radii apart, or placed exactly at an obstacle's surface, passes despite rounding.
constexpr double kTouchTolerance = 1e-9;

/// How many robots ahead the monitor asks for a robot's definition.
constexpr int kPrefetchAhead = 4;

std::string metres(double v) {
  std::ostringstream s;
  s << std::setprecision(3) << v;
  return s.str();
}

}  // namespace

void World::checkStart() const {
  const Impl& m = *impl_;
  auto overlap = [&](int i, const std::string& what, const std::string& other, int index) {
    const std::string reason = "at " + str(m.q(i)) + " overlaps " + what + " at the start";
    return EngineError("robot", i, "position", reason, "robot " + std::to_string(i) + " " + reason, other, index);
  };
  NeighbourGrid grid;
  double cell = 0.02;
  for (const auto& r : m.robots) cell = std::max(cell, 2 * r.radius);
  grid.build(m.pos.data(), m.n(), cell);
  std::vector<int> near;
  for (int i = 0; i < m.n(); ++i) {
    const Vec2 qi = m.q(i);
    const double ri = m.robots[i].radius;
    int obstacle = -1;  // the first obstacle the robot overlaps (pieces are gathered in no fixed order)
    m.obstacle_world.gather(qi, ri, near);
    for (int k : near)
      if (signedDistance(m.pieces[k], qi) < ri - kTouchTolerance && (obstacle < 0 || m.pieces[k].obstacle < obstacle))
        obstacle = m.pieces[k].obstacle;
    if (obstacle >= 0) throw overlap(i, m.obstacles[obstacle].name, "obstacle", obstacle);
    int earlier = -1;  // the earliest robot it overlaps
    grid.forEachNear(qi, [&](int j) {
      if (j < i && (earlier < 0 || j < earlier) && (m.q(j) - qi).norm() < ri + m.robots[j].radius - kTouchTolerance)
        earlier = j;
    });
    if (earlier >= 0) {
      const double gap = (m.q(earlier) - qi).norm(), sum = ri + m.robots[earlier].radius;
      throw overlap(i, "robot " + std::to_string(earlier) + " at " + str(m.q(earlier)) + " (centres " + metres(gap) +
                           " m apart, radii sum " + metres(sum) + " m)",
                    "robot", earlier);
    }
  }
}

void World::Impl::monitorRobot(int i, Scratch& s, ObstacleWorld::Around* near) {
  const RobotDef& r = robots[i];
  const Vec2 qi = q(i);
  auto& st = overlaps[i];
  auto& events = new_collisions[i];
  events.clear();

  // Clearances feed only the run's minima, so a pair or a piece that surely lies farther than
  // the minimum so far (and does not overlap) can be skipped without changing any result:
  // robot i's own clearance is then exact below that bound, and the minima exact everywhere.
  std::vector<int>& now = s.now;
  now.clear();
  double rr = 1e300;
  const double bound_rr = std::max(monitor_bound_rr, 0.0);
  grid.forEachNearSlotWithin(qi, bound_rr + r.radius + max_radius, [&](const NeighbourGrid::Slot& o) {
    if (o.index <= i) return;
    const Vec2 d = Vec2(o.x, o.y) - qi;
    const double d2 = d.squaredNorm();
    const double reach = bound_rr + r.radius + o.radius;
    if (d2 > reach * reach * (1 + 1e-9)) return;  // gap > bound: neither the minimum nor an overlap
    const double gap = d.norm() - r.radius - o.radius;
    rr = std::min(rr, gap);
    if (gap < 0) now.push_back(o.index);
  });
  std::sort(now.begin(), now.end());
  for (int j : now)
    if (!std::binary_search(st.robots.begin(), st.robots.end(), j)) events.push_back({step, false, i, j});
  if (now != st.robots) st.robots = now;
  clear_rr[i] = rr;

  now.clear();
  double ro = 1e300;
  // Within the vision radius, and never less than the body: an overlap is seen whatever the robot sees.
  const double square = std::max(r.vision_radius, r.radius);
  const double reach_ro = std::max(monitor_bound_ro, 0.0) + r.radius;
  if (near) obstacle_world.around(qi, r.vision_radius, *near);  // the pieces sensing will need
  if (reach_ro + ObstacleWorld::slack(std::abs(qi.x()) + std::abs(qi.y()) + square) < square) {
    // Every piece that can come within the bound lies inside the square: test those alone.
    if (near) obstacle_world.within(*near, reach_ro, s.near);  // the same pieces, one gather fewer
    else obstacle_world.gatherWithin(qi, reach_ro, s.near);
  } else {
    obstacle_world.gather(qi, square, s.near);
  }
  for (int k : s.near) {
    const double gap = signedDistance(pieces[k], qi) - r.radius;
    ro = std::min(ro, gap);
    if (gap < 0) now.push_back(pieces[k].obstacle);
  }
  std::sort(now.begin(), now.end());
  now.erase(std::unique(now.begin(), now.end()), now.end());
  for (int o : now)
    if (!std::binary_search(st.obstacles.begin(), st.obstacles.end(), o)) events.push_back({step, true, i, o});
  if (now != st.obstacles) st.obstacles = now;
  clear_ro[i] = ro;

  if (arrival[i] < 0 && (qi - r.target).norm() <= r.goal_radius) arrival[i] = step;
}

void World::Impl::monitorBlock(std::int64_t block_index, Scratch& s, std::vector<ObstacleWorld::Around>* arounds) {
  BlockSummary& blk = blocks[block_index];
  blk = BlockSummary{};
  const int lo = static_cast<int>(block_index * block), hi = std::min(n(), lo + static_cast<int>(block));
  if (arounds && static_cast<int>(arounds->size()) < hi - lo) arounds->resize(hi - lo);
  // A robot's definition (256 bytes) is first read here in a step, from memory: each is asked
  // for a few robots ahead (the block's sensing, deciding and integration then find them in cache).
  const auto prefetch = [&](int j) {
    const char* def = reinterpret_cast<const char*>(&robots[j]);
    for (std::size_t b = 0; b < sizeof(RobotDef); b += 64) __builtin_prefetch(def + b);
  };
  for (int j = lo; j < std::min(hi, lo + kPrefetchAhead); ++j) prefetch(j);
  for (int i = lo; i < hi; ++i) {
    if (i + kPrefetchAhead < hi) prefetch(i + kPrefetchAhead);
    monitorRobot(i, s, arounds ? &(*arounds)[i - lo] : nullptr);
    blk.rr = std::min(blk.rr, clear_rr[i]);
    blk.ro = std::min(blk.ro, clear_ro[i]);
    blk.arrived += arrival[i] >= 0;
    blk.events = blk.events || !new_collisions[i].empty();
  }
  blk.monitored = true;
}

void World::Impl::monitorAll() {
  monitor_bound_rr = outcome.min_clearance_robot_robot;
  monitor_bound_ro = outcome.min_clearance_robot_obstacle;
  pool.parallelFor(
      static_cast<std::int64_t>(blocks.size()),
      [&](std::int64_t b, std::int64_t e) {
        Scratch& s = threadScratch();
        for (std::int64_t blk = b; blk < e; ++blk) monitorBlock(blk, s);
      },
      1);
  reduceMonitor();
  monitor_pending = false;
}

void World::Impl::reduceMonitor() {
  // Serial reduction in robot order: the log and the counters never depend on threads.
  // (The minima and the count are exact whatever the grouping.)
  int arrived = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const BlockSummary& blk = blocks[b];
    if (blk.events) {
      const int lo = static_cast<int>(b * block), hi = std::min(n(), lo + static_cast<int>(block));
      for (int i = lo; i < hi; ++i)
        for (const auto& ev : new_collisions[i]) {
          collisions.push_back(ev);
          ++(ev.with_obstacle ? outcome.robot_obstacle_collisions : outcome.robot_robot_collisions);
        }
    }
    outcome.min_clearance_robot_robot = std::min(outcome.min_clearance_robot_robot, blk.rr);
    outcome.min_clearance_robot_obstacle = std::min(outcome.min_clearance_robot_obstacle, blk.ro);
    arrived += blk.arrived;
  }
  outcome.arrived = arrived;
  outcome.steps = step;
}

}  // namespace swarmnav
