#include "neighbour_grid.hpp"

#include <algorithm>

namespace swarmnav {

void NeighbourGrid::build(const double* positions, int n, double cell) {
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  std::uint64_t buckets = 16;
  while (buckets < 2ull * static_cast<std::uint64_t>(n)) buckets <<= 1;
  mask_ = buckets - 1;
  cell_x_.resize(n);
  cell_y_.resize(n);
  bucket_of_.resize(n);
  order_.resize(n);
  start_.assign(buckets + 1, 0);
  for (int i = 0; i < n; ++i) {
    cell_x_[i] = cellOf(positions[2 * i]);
    cell_y_[i] = cellOf(positions[2 * i + 1]);
    bucket_of_[i] = bucket(cell_x_[i], cell_y_[i]);
    ++start_[bucket_of_[i] + 1];
  }
  for (std::uint64_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  // Stable counting sort: within a bucket robots stay in index order.
  fill_.assign(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i) order_[fill_[bucket_of_[i]]++] = i;
}

}  // namespace swarmnav
