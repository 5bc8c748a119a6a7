#include "spatial/neighbour_grid.hpp"

#include <algorithm>
#include <climits>

namespace swarmnav {

void NeighbourGrid::build(const double* positions, int n, double cell, const double* velocities,
                          const double* radii, bool allow_dense) {
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  slots_.resize(n);
  key_of_.resize(n);
  // Cells first (kept in the slots' place for now), and the rectangle they span.
  std::int64_t lx = INT64_MAX, ly = INT64_MAX, hx = INT64_MIN, hy = INT64_MIN;
  for (int i = 0; i < n; ++i) {
    Slot& s = slots_[i];
    s.cx = cellOf(positions[2 * i]);
    s.cy = cellOf(positions[2 * i + 1]);
    lx = std::min(lx, s.cx), ly = std::min(ly, s.cy), hx = std::max(hx, s.cx), hy = std::max(hy, s.cy);
  }
  // Dense when the rectangle holds at most about four cells per robot (and its size is sane).
  const double w = n > 0 ? static_cast<double>(hx) - static_cast<double>(lx) + 1 : 0;
  const double h = n > 0 ? static_cast<double>(hy) - static_cast<double>(ly) + 1 : 0;
  dense_ = allow_dense && n > 0 && w * h <= 4.0 * n + 64;
  std::uint64_t keys;
  if (dense_) {
    x0_ = lx, y0_ = ly, width_ = static_cast<std::int64_t>(w), height_ = static_cast<std::int64_t>(h);
    keys = static_cast<std::uint64_t>(width_ * height_);
    for (int i = 0; i < n; ++i)
      key_of_[i] = static_cast<std::uint32_t>((slots_[i].cy - y0_) * width_ + (slots_[i].cx - x0_));
  } else {
    std::uint64_t buckets = 16;
    while (buckets < 2ull * static_cast<std::uint64_t>(n)) buckets <<= 1;
    mask_ = buckets - 1;
    keys = buckets;
    for (int i = 0; i < n; ++i) key_of_[i] = bucket(slots_[i].cx, slots_[i].cy);
  }
  start_.assign(keys + 1, 0);
  for (int i = 0; i < n; ++i) ++start_[key_of_[i] + 1];
  std::uint32_t fullest = 0;  // robots in the fullest cell (or bucket, which holds whole cells)
  for (std::uint64_t k = 0; k < keys; ++k) fullest = std::max(fullest, start_[k + 1]), start_[k + 1] += start_[k];
  near_bound_ = std::min<std::size_t>(static_cast<std::size_t>(n), 9 * std::size_t{fullest});
  // Stable counting sort: within a cell (or bucket) robots stay in index order.
  fill_.assign(start_.begin(), start_.end() - 1);
  std::vector<Slot>& out = slots_;
  for (int i = 0; i < n; ++i) {
    Slot& s = out[fill_[key_of_[i]]++];
    s.x = positions[2 * i];
    s.y = positions[2 * i + 1];
    s.cx = cellOf(s.x);
    s.cy = cellOf(s.y);
    s.vx = velocities ? velocities[2 * i] : 0.0;
    s.vy = velocities ? velocities[2 * i + 1] : 0.0;
    s.radius = radii ? radii[i] : 0.0;
    s.index = i;
  }
}

}  // namespace swarmnav
