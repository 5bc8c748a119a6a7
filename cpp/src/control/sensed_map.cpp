#include "swarmnav/control/sensed_map.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

namespace swarmnav {

void SensedMap::grow() {
  std::vector<std::uint64_t> keys = std::move(keys_);
  std::vector<std::uint8_t> levels = std::move(levels_);
  const std::size_t size = keys.empty() ? 32 : 2 * keys.size();
  keys_.assign(size, 0);
  levels_.assign(size, 0);
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (levels[i] != 0) {
      const std::size_t j = slotOf(keys[i]);
      keys_[j] = keys[i];
      levels_[j] = levels[i];
    }
}

void SensedMap::raise(int x, int y, std::uint8_t to) {
  const std::uint64_t k = key(x, y);
  if (keys_.empty()) grow();
  std::size_t i = slotOf(k);
  if (levels_[i] == 0) {  // a new cell
    if (4 * (static_cast<std::size_t>(cells_) + 1) > 3 * keys_.size()) grow(), i = slotOf(k);
    keys_[i] = k;
    ++cells_;
  }
  levels_[i] = std::max(levels_[i], to);  // to >= kNear: the slot is taken
  if (hi_x_ < lo_x_) {
    lo_x_ = hi_x_ = x;
    lo_y_ = hi_y_ = y;
  } else {
    lo_x_ = std::min(lo_x_, x), hi_x_ = std::max(hi_x_, x);
    lo_y_ = std::min(lo_y_, y), hi_y_ = std::max(hi_y_, y);
  }
}

bool SensedMap::addHit(const Vec2& point) {
  const int cx = cellOf(point.x()), cy = cellOf(point.y());
  if (levelAt(cx, cy) == kWall) return false;
  ++walls_;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int ring = std::max(std::abs(dx), std::abs(dy));
      raise(cx + dx, cy + dy, ring == 0 ? kWall : ring == 1 ? kClosed : kNear);
    }
  return true;
}

bool SensedMap::segmentOpen(const Vec2& a, const Vec2& b) const {
  // Samples every quarter cell, so the segment cannot slip between two closed cells. A closed
  // stretch at the very start (within two cells of a, no wall cell but a's own) is allowed: the
  // robot may stand next to a wall, and may leave it, but not look through it.
  if (cells_ == 0) return true;
  const double length = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / (0.25 * cell_))));
  // Only the samples inside the known cells' box can meet a closed cell; the ones before it are
  // unseen (free), which ends a start in a closed zone. Clipped with a cell to spare either way.
  double t0 = 0.0, t1 = 1.0;
  const double lo[2] = {(lo_x_ - 1) * cell_, (lo_y_ - 1) * cell_}, hi[2] = {(hi_x_ + 2) * cell_, (hi_y_ + 2) * cell_};
  for (int axis = 0; axis < 2; ++axis) {
    const double from = a[axis], delta = b[axis] - a[axis];
    if (std::abs(delta) < 1e-300) {
      if (from < lo[axis] || from > hi[axis]) return true;
      continue;
    }
    double u = (lo[axis] - from) / delta, v = (hi[axis] - from) / delta;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u), t1 = std::min(t1, v);
  }
  if (t0 > t1) return true;
  const int k0 = std::max(0, static_cast<int>(std::floor(t0 * n)) - 1);
  const int k1 = std::min(n, static_cast<int>(std::ceil(t1 * n)) + 1);
  int last_x = 1 << 30, last_y = 0;
  bool leaving = k0 == 0;
  for (int k = k0; k <= k1; ++k) {
    const double t = static_cast<double>(k) / n;
    const Vec2 p = a + (b - a) * t;
    const int x = cellOf(p.x()), y = cellOf(p.y());
    if (x == last_x && y == last_y) continue;
    last_x = x, last_y = y;
    const std::uint8_t l = levelAt(x, y);
    if (l < kClosed) {
      leaving = false;
    } else if (!leaving || t * length > 2.0 * cell_ || (l >= kWall && k > 0)) {
      return false;  // a wall cell is passable only as the robot's own cell
    }
  }
  return true;
}

bool SensedMap::plan(const Vec2& from, const Vec2& goal, double goal_radius, double margin,
                     std::vector<Vec2>& path) const {
  path.clear();
  const int m = static_cast<int>(std::ceil(margin / cell_));
  const int sx = cellOf(from.x()), sy = cellOf(from.y());
  const int gx = cellOf(goal.x()), gy = cellOf(goal.y());
  int lx = std::min(sx, gx), ly = std::min(sy, gy), hx = std::max(sx, gx), hy = std::max(sy, gy);
  if (hi_x_ >= lo_x_) lx = std::min(lx, lo_x_), ly = std::min(ly, lo_y_), hx = std::max(hx, hi_x_), hy = std::max(hy, hi_y_);
  lx -= m, ly -= m, hx += m, hy += m;
  const int w = hx - lx + 1, h = hy - ly + 1;
  const long cells = static_cast<long>(w) * h;
  if (cells > 1'000'000) return false;  // a map this large is not searched (9 MB of scratch)

  thread_local std::vector<std::uint8_t> grid;
  thread_local std::vector<float> g;
  thread_local std::vector<int> parent;
  grid.assign(cells, 0);
  g.assign(cells, INFINITY);
  parent.assign(cells, -1);
  // Rasterise the known cells into the box (order-independent: each cell gets its own level).
  for (std::size_t s = 0; s < keys_.size(); ++s) {
    if (levels_[s] == 0) continue;
    const int x = keyX(keys_[s]), y = keyY(keys_[s]);
    if (x >= lx && x <= hx && y >= ly && y <= hy) grid[(y - ly) * w + (x - lx)] = levels_[s];
  }
  const auto centre = [&](int i) { return Vec2((lx + i % w + 0.5) * cell_, (ly + i / w + 0.5) * cell_); };
  const double reach = std::max(goal_radius * 0.6, 0.5 * cell_);
  const auto heuristic = [&](int i) {
    const Vec2 c = centre(i);
    const double dx = std::abs(c.x() - goal.x()) / cell_, dy = std::abs(c.y() - goal.y()) / cell_;
    const double octile = std::max(dx, dy) + (std::sqrt(2.0) - 1) * std::min(dx, dy);
    return std::max(0.0, octile - reach / cell_ - 1.0);
  };
  using Node = std::tuple<float, float, int>;  // f, −g (deeper first on ties), index: deterministic order
  std::priority_queue<Node, std::vector<Node>, std::greater<Node>> open;
  const int start = (sy - ly) * w + (sx - lx);
  g[start] = 0;
  open.emplace(static_cast<float>(heuristic(start)), 0.0f, start);
  static const int DX[8] = {1, -1, 0, 0, 1, 1, -1, -1}, DY[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  int found = -1;
  while (!open.empty()) {
    const auto [f, neg_g, i] = open.top();
    open.pop();
    if (-neg_g > g[i]) continue;
    if ((centre(i) - goal).norm() <= reach) {
      found = i;
      break;
    }
    const int x = i % w, y = i / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + DX[k], ny = y + DY[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int j = ny * w + nx;
      // Closed cells are passable only while leaving the closed zone the robot stands in.
      const bool leaving = grid[i] >= kClosed && grid[j] < kWall;
      if (grid[j] >= kClosed && !leaving) continue;
      if (k >= 4 && (grid[y * w + nx] >= kWall || grid[ny * w + x] >= kWall)) continue;  // no corner cutting
      const float step = (k >= 4 ? 1.41421356f : 1.0f) * (grid[j] == kNear ? 3.0f : grid[j] >= kClosed ? 6.0f : 1.0f);
      const float ng = g[i] + step;
      if (ng < g[j]) {
        g[j] = ng;
        parent[j] = i;
        open.emplace(static_cast<float>(ng + heuristic(j)), -ng, j);
      }
    }
  }
  if (found < 0) return false;
  for (int i = found; i >= 0; i = parent[i]) path.push_back(centre(i));
  std::reverse(path.begin(), path.end());
  path.front() = from;
  path.push_back(goal);
  return true;
}

}  // namespace swarmnav
