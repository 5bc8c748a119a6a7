// The escape search over the robot's own map (SensedMap::plan) against a plain A* written here
// from its definition: every node goes through one binary heap, ordered lower f, then higher g,
// then lower cell. The search's shortcuts (a node held out of the heap) must expand the same
// cells in the same order: the same way, cell for cell, and the same count of expansions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <vector>

#include "support/rng.hpp"
#include "swarmnav/control/sensed_map.hpp"

namespace swarmnav {
namespace {

struct Reference {
  std::vector<Vec2> path;
  long expanded = 0;
  bool found = false;
};

// The search on the box of the start's and the goal's cells grown by the margin (the tests keep
// every known cell inside it, so this is plan()'s box too), with the map's levels read cell by cell.
Reference plainAStar(const SensedMap& m, const Vec2& from, const Vec2& goal, double goal_radius, double margin) {
  const double cell = m.cell();
  const auto cellOf = [&](double v) { return static_cast<int>(std::floor(v / cell)); };
  const int grow = static_cast<int>(std::ceil(margin / cell));
  const int sx = cellOf(from.x()), sy = cellOf(from.y()), gx = cellOf(goal.x()), gy = cellOf(goal.y());
  const int lx = std::min(sx, gx) - grow, ly = std::min(sy, gy) - grow;
  const int w = std::max(sx, gx) + grow - lx + 1, h = std::max(sy, gy) + grow - ly + 1;
  const auto centre = [&](int i) { return Vec2((lx + i % w + 0.5) * cell, (ly + i / w + 0.5) * cell); };
  std::vector<std::uint8_t> level(static_cast<std::size_t>(w) * h);
  for (int i = 0; i < w * h; ++i) level[i] = m.level(centre(i));

  const double reach = std::max(goal_radius * 0.6, 0.5 * cell), slack = 1.0824 * reach / cell;
  const auto heuristic = [&](int i) -> std::uint32_t {
    const Vec2 c = centre(i);
    const double dx = std::abs(c.x() - goal.x()) / cell, dy = std::abs(c.y() - goal.y()) / cell;
    const double lo = std::min(dx, dy), hi = std::max(dx, dy);
    const double cost = 70 * (hi - lo - slack) + 99 * lo;
    return cost > 0 ? static_cast<std::uint32_t>(cost) : 0u;
  };
  struct Node {
    std::uint32_t f, g;
    int cell;
  };
  const auto after = [](const Node& a, const Node& b) {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.cell > b.cell;
  };
  std::priority_queue<Node, std::vector<Node>, decltype(after)> open(after);
  std::vector<std::uint32_t> g(level.size(), UINT32_MAX);
  std::vector<int> parent(level.size(), -1);
  const auto inGoal = [&](int i) { return (centre(i) - goal).norm() <= reach; };
  const int start = (sy - ly) * w + (sx - lx);
  g[start] = 0;
  open.push({heuristic(start), 0, start});
  int found = inGoal(start) ? start : -1;
  Reference out;
  static const int DX[8] = {1, -1, 0, 0, 1, 1, -1, -1}, DY[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (found < 0 && !open.empty()) {
    const Node top = open.top();
    open.pop();
    if (top.g > g[top.cell]) continue;
    ++out.expanded;
    const int x = top.cell % w, y = top.cell / w;
    const std::uint8_t here = level[top.cell];
    for (int k = 0; k < 8 && found < 0; ++k) {
      const int nx = x + DX[k], ny = y + DY[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int j = ny * w + nx;
      const std::uint8_t there = level[j];
      const bool leaving = here >= SensedMap::kClosed && there < SensedMap::kWall;
      if (there >= SensedMap::kClosed && !leaving) continue;
      if (k >= 4 && (level[y * w + nx] >= SensedMap::kWall || level[ny * w + x] >= SensedMap::kWall)) continue;
      const std::uint32_t ng = top.g + (k >= 4 ? 99u : 70u) *
                                           (there == SensedMap::kNear ? 3u : there >= SensedMap::kClosed ? 6u : 1u);
      if (ng < g[j]) {
        g[j] = ng, parent[j] = top.cell;
        if (inGoal(j)) found = j;
        else open.push({ng + heuristic(j), ng, j});
      }
    }
  }
  if (found < 0) return out;
  out.found = true;
  for (int i = found; i >= 0; i = parent[i]) out.path.push_back(centre(i));
  std::reverse(out.path.begin(), out.path.end());
  out.path.front() = from;
  out.path.push_back(goal);
  return out;
}

TEST(EscapeSearch, ExpandsTheSameCellsInTheSameOrderAsAPlainAStar) {
  test_support::Rng rng{7};
  auto u = [&] { return rng.uniform(0.0, 1.0); };
  int compared = 0, no_way = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // Start near the origin, the goal 20–60 m off; 2–7 walls (straight runs of hits) between
    // them, each at least 3 m inside the start–goal box, so that the box is the two ends' cells.
    const Vec2 from(0.1 + u(), 0.1 + u());
    const Vec2 goal(20 + 40 * u(), 20 + 40 * u());
    SensedMap m(0.5);
    const int walls = 2 + static_cast<int>(6 * u());
    for (int k = 0; k < walls; ++k) {
      const Vec2 a(3 + (goal.x() - 6) * u(), 3 + (goal.y() - 6) * u());
      const double turn = 2 * M_PI * u(), length = 3 + 15 * u();
      const Vec2 d(std::cos(turn), std::sin(turn));
      for (double s = 0; s <= length; s += 0.2) {
        const Vec2 p = a + s * d;
        if (p.x() > 3 && p.y() > 3 && p.x() < goal.x() - 3 && p.y() < goal.y() - 3) m.addHit(p);
      }
    }
    const double goal_radius = 0.5 + 2 * u(), margin = 2 + 4 * u();
    std::vector<Vec2> path;
    long expanded = 0;
    const bool found = m.plan(from, goal, goal_radius, margin, path, &expanded);
    const Reference ref = plainAStar(m, from, goal, goal_radius, margin);
    ASSERT_EQ(found, ref.found) << "trial " << trial;
    EXPECT_EQ(expanded, ref.expanded) << "trial " << trial;
    ASSERT_EQ(path.size(), ref.path.size()) << "trial " << trial;
    for (std::size_t k = 0; k < path.size(); ++k) EXPECT_EQ(path[k], ref.path[k]) << "trial " << trial << " point " << k;
    ++compared;
    no_way += !found;
  }
  EXPECT_EQ(compared, 60);
  EXPECT_LT(no_way, 30);  // most layouts have a way: the comparison covers whole searches
}

}  // namespace
}  // namespace swarmnav
