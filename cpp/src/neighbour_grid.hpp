#pragma once
// A hashed uniform grid over robot positions, rebuilt every step by a counting sort.
// Hashing keeps memory at O(N) however far apart robots wander.
#include <cmath>
#include <cstdint>
#include <vector>

#include "swarmnav/vec2.hpp"

namespace swarmnav {

class NeighbourGrid {
 public:
  /// Buckets n positions (row-major n×2) into square cells of side `cell`.
  void build(const double* positions, int n, double cell);

  /// Calls f(j) for every robot j in the 3×3 cells around p (each robot once, p's own included),
  /// in a fixed order that depends only on positions and indices.
  template <class F>
  void forEachNear(const Vec2& p, F&& f) const {
    const std::int64_t cx = cellOf(p.x()), cy = cellOf(p.y());
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::int64_t x = cx + dx, y = cy + dy;
        const std::uint32_t b = bucket(x, y);
        for (std::uint32_t k = start_[b]; k < start_[b + 1]; ++k) {
          const int j = order_[k];
          // Another cell can share this bucket: keep only robots really in cell (x, y).
          if (cell_x_[j] == x && cell_y_[j] == y) f(j);
        }
      }
  }

  double cellSize() const { return cell_; }

 private:
  std::int64_t cellOf(double v) const { return static_cast<std::int64_t>(std::floor(v * inv_cell_)); }
  std::uint32_t bucket(std::int64_t x, std::int64_t y) const {
    const std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::uint32_t>((h ^ (h >> 29)) & mask_);
  }

  double cell_ = 1.0, inv_cell_ = 1.0;
  std::uint64_t mask_ = 0;
  std::vector<std::int64_t> cell_x_, cell_y_;
  std::vector<std::uint32_t> bucket_of_, start_, fill_;
  std::vector<int> order_;
};

}  // namespace swarmnav
