#pragma once
// A hashed uniform grid over robot positions, rebuilt every step by a counting sort.
// Hashing keeps memory at O(N) however far apart robots wander. Each robot's position (and, when
// given, velocity and radius) is copied into its slot in bucket order, so that a query reads a
// few contiguous runs of memory instead of jumping through the robot arrays.
#include <cmath>
#include <cstdint>
#include <vector>

#include "swarmnav/vec2.hpp"

namespace swarmnav {

class NeighbourGrid {
 public:
  /// One robot as a query sees it (copies, in slot order).
  struct Slot {
    std::int64_t cx, cy;  ///< cell coordinates
    double x, y;          ///< position
    double vx, vy;        ///< velocity (0 when not given)
    double radius;        ///< body radius (0 when not given)
    int index;            ///< robot index
  };

  /// Buckets n positions (row-major n×2) into square cells of side `cell`.
  /// velocities (n×2) and radii (n) are optional and copied into the slots.
  void build(const double* positions, int n, double cell, const double* velocities = nullptr,
             const double* radii = nullptr);

  /// Calls f(const Slot&) for every robot in the 3×3 cells around p (each robot once, p's own
  /// included), in a fixed order that depends only on positions and indices: cells row by row,
  /// robots of a cell by ascending index.
  template <class F>
  void forEachNearSlot(const Vec2& p, F&& f) const {
    const std::int64_t cx = cellOf(p.x()), cy = cellOf(p.y());
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::int64_t x = cx + dx, y = cy + dy;
        const std::uint32_t b = bucket(x, y);
        const Slot* s = slots_.data() + start_[b];
        const Slot* e = slots_.data() + start_[b + 1];
        for (; s != e; ++s)
          // Another cell can share this bucket: keep only robots really in cell (x, y).
          if (s->cx == x && s->cy == y) f(*s);
      }
  }

  /// forEachNearSlot restricted to the cells of the 3×3 that come within `reach` of p: every robot
  /// within reach of p is visited (and others may be).
  template <class F>
  void forEachNearSlotWithin(const Vec2& p, double reach, F&& f) const {
    if (!(reach < cell_)) return forEachNearSlot(p, f);
    const std::int64_t cx = cellOf(p.x()), cy = cellOf(p.y());
    // Cell boundaries as floor() draws them, give or take rounding: a margin keeps this conservative.
    const double margin = 1e-9 * (std::abs(p.x()) + std::abs(p.y()) + cell_);
    const double r = reach + margin;
    const double fx = p.x() - cx * cell_, fy = p.y() - cy * cell_;  // offset inside its cell
    const bool left = fx <= r, right = cell_ - fx <= r, down = fy <= r, up = cell_ - fy <= r;
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      if ((dy < 0 && !down) || (dy > 0 && !up)) continue;
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        if ((dx < 0 && !left) || (dx > 0 && !right)) continue;
        if (dx != 0 && dy != 0) {  // a corner cell: the distance to its corner decides
          const double ex = dx < 0 ? fx : cell_ - fx, ey = dy < 0 ? fy : cell_ - fy;
          if (ex * ex + ey * ey > r * r) continue;
        }
        const std::int64_t x = cx + dx, y = cy + dy;
        const std::uint32_t b = bucket(x, y);
        const Slot* s = slots_.data() + start_[b];
        const Slot* e = slots_.data() + start_[b + 1];
        for (; s != e; ++s)
          if (s->cx == x && s->cy == y) f(*s);
      }
    }
  }

  /// Calls f(j) for every robot j in the 3×3 cells around p, in the order of forEachNearSlot.
  template <class F>
  void forEachNear(const Vec2& p, F&& f) const {
    forEachNearSlot(p, [&](const Slot& s) { f(s.index); });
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
  std::vector<std::uint32_t> bucket_of_, start_, fill_;
  std::vector<Slot> slots_;
};

}  // namespace swarmnav
