#pragma once
// A uniform grid over robot positions, rebuilt every step by a counting sort. Each robot's
// position (and, when given, velocity and radius) is copied into its slot in cell order, so that
// a query reads a few contiguous runs of memory instead of jumping through the robot arrays.
// When the robots' cells span a compact rectangle (at most a few cells per robot) the cells are
// indexed densely, row by row: a 3×3 query is then three contiguous runs of slots. Otherwise the
// cells are hashed, which keeps memory at O(N) however far apart robots wander. Both visit the
// same robots in the same order.
#include <cmath>
#include <cstdint>
#include <vector>

#include "swarmnav/floor_to.hpp"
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
  /// allow_dense = false forces the hashed layout (for tests: both layouts answer alike).
  void build(const double* positions, int n, double cell, const double* velocities = nullptr,
             const double* radii = nullptr, bool allow_dense = true);
  bool dense() const { return dense_; }

  /// Calls f(const Slot&) for every robot in the 3×3 cells around p (each robot once, p's own
  /// included), in a fixed order that depends only on positions and indices: cells row by row
  /// (y, then x, ascending), robots of a cell by ascending index.
  template <class F>
  void forEachNearSlot(const Vec2& p, F&& f) const {
    const std::int64_t cx = cellOf(p.x()), cy = cellOf(p.y());
    for (std::int64_t dy = -1; dy <= 1; ++dy) scanRow(cx - 1, cx + 1, cy + dy, f);
  }

  /// forEachNearSlot restricted to the cells of the 3×3 that come within `reach` of p: every robot
  /// within reach of p is visited (and others may be), in the same order.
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
      std::int64_t x0 = left ? -1 : 0, x1 = right ? 1 : 0;
      if (dy != 0) {  // corner cells: the distance to their corner decides
        const double ey = dy < 0 ? fy : cell_ - fy;
        if (x0 < 0 && fx * fx + ey * ey > r * r) x0 = 0;
        if (x1 > 0 && (cell_ - fx) * (cell_ - fx) + ey * ey > r * r) x1 = 0;
      }
      scanRow(cx + x0, cx + x1, cy + dy, f);
    }
  }

  /// Calls f(j) for every robot j in the 3×3 cells around p, in the order of forEachNearSlot.
  template <class F>
  void forEachNear(const Vec2& p, F&& f) const {
    forEachNearSlot(p, [&](const Slot& s) { f(s.index); });
  }

  double cellSize() const { return cell_; }
  /// At least the number of robots forEachNearSlot visits around any point (nine times the
  /// fullest cell's, at most all): room enough to keep every one of them.
  std::size_t nearBound() const { return near_bound_; }

 private:
  /// Calls f for the robots of cells x0..x1 of row y, cell by cell.
  template <class F>
  void scanRow(std::int64_t x0, std::int64_t x1, std::int64_t y, F& f) const {
    if (dense_) {
      const std::int64_t row = y - y0_;
      if (row < 0 || row >= height_) return;
      x0 = std::max<std::int64_t>(x0 - x0_, 0);
      x1 = std::min<std::int64_t>(x1 - x0_, width_ - 1);
      if (x0 > x1) return;
      const std::uint32_t* start = start_.data() + row * width_;
      for (const Slot *s = slots_.data() + start[x0], *e = slots_.data() + start[x1 + 1]; s != e; ++s) f(*s);
      return;
    }
    for (std::int64_t x = x0; x <= x1; ++x) {
      const std::uint32_t b = bucket(x, y);
      for (const Slot *s = slots_.data() + start_[b], *e = slots_.data() + start_[b + 1]; s != e; ++s)
        // Another cell can share this bucket: keep only robots really in cell (x, y).
        if (s->cx == x && s->cy == y) f(*s);
    }
  }
  std::int64_t cellOf(double v) const { return floorTo<std::int64_t>(v * inv_cell_); }
  std::uint32_t bucket(std::int64_t x, std::int64_t y) const {
    const std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::uint32_t>((h ^ (h >> 29)) & mask_);
  }

  double cell_ = 1.0, inv_cell_ = 1.0;
  bool dense_ = false;
  std::int64_t x0_ = 0, y0_ = 0, width_ = 0, height_ = 0;  // the dense rectangle, in cells
  std::uint64_t mask_ = 0;
  std::size_t near_bound_ = 0;
  std::vector<std::uint32_t> key_of_, start_, fill_;  // key: dense cell index or hash bucket
  std::vector<Slot> slots_;
};

}  // namespace swarmnav
