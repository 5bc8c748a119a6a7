#include "neighbour_grid.hpp"

#include <algorithm>

namespace swarmnav {

void NeighbourGrid::build(const double* positions, int n, double cell, const double* velocities,
                          const double* radii) {
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  std::uint64_t buckets = 16;
  while (buckets < 2ull * static_cast<std::uint64_t>(n)) buckets <<= 1;
  mask_ = buckets - 1;
  bucket_of_.resize(n);
  slots_.resize(n);
  start_.assign(buckets + 1, 0);
  for (int i = 0; i < n; ++i) {
    const std::uint32_t b = bucket(cellOf(positions[2 * i]), cellOf(positions[2 * i + 1]));
    bucket_of_[i] = b;
    ++start_[b + 1];
  }
  for (std::uint64_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  // Stable counting sort: within a bucket robots stay in index order.
  fill_.assign(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i) {
    Slot& s = slots_[fill_[bucket_of_[i]]++];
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
