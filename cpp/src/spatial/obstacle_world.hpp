#pragma once
// The Box2D adapter for static obstacles: a Box2D world that holds the obstacles only, so that
// ray casts never pay for robots. Box2D keeps the shapes and does every exact ray cast; in front
// of it sits a static grid of the pieces (hashed cells, and a dense array of them when they fill
// a rectangle), built once, that answers "which pieces are near"
// without walking Box2D's tree, and a conservative bounding-circle test that skips the ray casts
// that cannot hit. Read-only after finalize(): safe to query from many threads. Box2D stays in
// obstacle_world.cpp: no b2 type is used here beyond forward-declared pointers.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "spatial/obstacle_piece.hpp"
#include "swarmnav/control/perception.hpp"
#include "swarmnav/floor_to.hpp"

class b2Body;
class b2Fixture;
class b2World;

namespace swarmnav {

class ObstacleWorld {
 public:
  ObstacleWorld();
  ~ObstacleWorld();
  ObstacleWorld(const ObstacleWorld&) = delete;
  ObstacleWorld& operator=(const ObstacleWorld&) = delete;
  /// Adds one convex piece as a fixture of a static body; the piece must be valid.
  void add(const ObstaclePiece& piece, int piece_index);
  bool empty() const { return fixtures_.empty(); }
  int size() const { return static_cast<int>(fixtures_.size()); }

  /// Builds the static grid of pieces with square cells of side `cell` (m). Called by the world
  /// before its first step; a query before that builds it with a default cell (thread-safe).
  /// allow_dense = false keeps the hashed cells alone (for tests: both answer alike).
  void finalize(double cell, bool allow_dense = true);
  bool dense() const { return dense_w_ > 0; }

  /// Indices of the pieces whose Box2D bounding box (the broad-phase fat AABB) overlaps the square
  /// of half-size r around c, sorted ascending: exactly the set b2World::QueryAABB reports.
  void gather(const Vec2& c, double r, std::vector<int>& out) const;

  /// Indices, sorted ascending, of every piece that a segment starting at c and no longer than r
  /// could hit: a conservative superset (bounding circles within reach of the disk), never missing one.
  void gatherDisk(const Vec2& c, double r, std::vector<int>& out) const;

  /// Closest hit of the segment from→to against the given pieces (ascending indices).
  /// @return the fraction of the segment at the hit, or a value > 1 when nothing is hit.
  /// Pieces whose bounding circle the segment misses are skipped: the result is the one of
  /// casting against every piece (a skipped piece could not report a hit).
  double rayCast(const std::vector<int>& pieces, const Vec2& from, const Vec2& to) const;

  /// Indices, ascending, of every piece whose bounding circle comes within `reach` of c: a superset
  /// of the pieces whose surface does.
  void gatherWithin(const Vec2& c, double reach, std::vector<int>& out) const;

  /// The pieces around one point, with what the culling tests need: one robot's obstacle sensing.
  struct Around {
    struct Item {
      double vx, vy;  // bounding-circle centre relative to the origin
      double reach;   // bounding-circle radius plus slack
      double lx, ly, hx, hy;  // Box2D's fat AABB relative to the origin, grown by the slack
      const b2Fixture* fixture;
      double radius;  // bounding-circle radius (exact geometry), for within()
      int piece;
      /// Whether the segment origin→e can meet the box (separating axes x, y and the segment's
      /// normal): false only when it surely cannot. Cuts long thin pieces, whose circle is loose.
      bool boxMayMeet(double ex, double ey) const {
        if (std::max(0.0, ex) < lx || std::min(0.0, ex) > hx || std::max(0.0, ey) < ly || std::min(0.0, ey) > hy)
          return false;
        const double c0 = ex * ly - ey * lx, c1 = ex * ly - ey * hx, c2 = ex * hy - ey * lx, c3 = ex * hy - ey * hx;
        return !((c0 > 0 && c1 > 0 && c2 > 0 && c3 > 0) || (c0 < 0 && c1 < 0 && c2 < 0 && c3 < 0));
      }
    };
    Vec2 origin{0.0, 0.0};
    double length = 0.0;       // the longest segment the items may be tested with
    bool one_list = false;     // the items came from one cell list (around()'s usual case)
    std::vector<Item> items;   // ascending piece order
    bool empty() const { return items.empty(); }
  };

  /// Fills `out` with gatherDisk(c, length) and the relative data of each piece.
  void around(const Vec2& c, double length, Around& out) const;

  /// The pieces of `a` that gatherWithin(a.origin, reach) reports, in the same order, by the same
  /// test on the same numbers, for reach ≤ a.length: the monitor's query from sensing's gather.
  void within(const Around& a, double reach, std::vector<int>& out) const;

  /// Whether the segment a.origin→to hits any piece of `a` (the answer of rayCast(...) <= 1 over
  /// them); `distance` = ‖to − origin‖ ≤ a.length.
  bool blocked(const Around& a, const Vec2& to, double distance) const;

  /// The ring of range rays from a.origin, each of length a.length: for every k, the ray
  /// origin→origin + dirs[k]·length is cast exactly as rayCast(pieces, origin, that end) would;
  /// `out` becomes the readings {dirs[k]·(f·length), f·length, k} of the rays that hit (fraction
  /// f ≤ 1), in ray order (what it held before is replaced: a robot's record of the last step
  /// keeps its room). dirs must be unit vectors at angles 2πk/rays (the candidate rays of a piece
  /// come from its angular extent; the exact culling test then runs on each).
  void castRing(const Around& a, const Vec2* dirs, int rays, std::vector<ObstacleReading>& out) const;
  /// The same ring, as fractions: fraction[k] = the hit's fraction of a.length for each ray k that
  /// hits; the other entries are left as they were.
  void castRing(const Around& a, const Vec2* dirs, int rays, double* fraction) const;

  /// atan2 within 2e-6 rad (a minimax polynomial; checked against std::atan2 in the tests).
  static double fastAtan2(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const double a = std::min(ax, ay) / std::max(ax, ay), s = a * a;
    double r = (((((-0.01172120 * s + 0.05265332) * s - 0.11643287) * s + 0.19354346) * s - 0.33262347) * s +
                0.99997726) * a;
    if (ay > ax) r = M_PI_2 - r;
    if (x < 0) r = M_PI - r;
    return y < 0 ? -r : r;
  }

  /// Slack for comparing double geometry with Box2D's float geometry: far larger than float
  /// rounding at the given coordinate magnitude (relative 6e-8), so that every test stays conservative.
  static double slack(double magnitude) { return 1e-4 + 4e-6 * magnitude; }

 private:
  struct Piece {
    b2Fixture* fixture = nullptr;
    double cx = 0, cy = 0;    // bounding circle centre
    double radius = 0;        // bounding circle radius (exact geometry, no margin)
    double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;  // Box2D's broad-phase (fat) box, float32 widened
  };

  void ensureIndex() const;
  void recreateInCellOrder(double cell);  // Box2D's fixtures made again, in the order of their cells
  void buildIndex(double cell) const;
  /// Calls f(const Item&) for every piece whose fat AABB may overlap the square of half-size r
  /// around c (a superset, each piece once, in ascending order when r + slack ≤ the cell size).
  /// Returns false when the candidates came unsorted (large r: caller sorts).
  template <class F>
  bool forEachCandidate(const Vec2& c, double r, F&& f) const;
  std::int64_t cellOf(double v) const { return floorTo<std::int64_t>(v * inv_cell_); }
  std::uint32_t bucket(std::int64_t x, std::int64_t y) const {
    const std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::uint32_t>((h ^ (h >> 29)) & mask_);
  }
  /// Whether a segment from→to could hit piece k (conservative: false only when it surely cannot).
  bool mayHit(int k, const Vec2& from, const Vec2& to) const;
  /// blocked()'s last steps for one piece whose circle the segment from→to meets: the box test,
  /// then Box2D's cast.
  __attribute__((noinline)) static bool segmentMeets(const Around::Item& n, const Vec2& from, const Vec2& to);
  /// The gathers' test: a bounding circle (centre dx, dy from the query point) within `reach` of
  /// it, give or take `margin`. One expression, so that gatherDisk, around and within, which must
  /// agree piece for piece, compute the very same bits.
  static bool circleWithin(double dx, double dy, double radius, double reach, double margin) {
    const double r = radius + reach + margin;
    return dx * dx + dy * dy <= r * r;
  }

  std::unique_ptr<b2World> world_;
  b2Body* body_ = nullptr;
  std::vector<b2Fixture*> fixtures_;  // by piece index
  std::vector<ObstaclePiece> shapes_;  // by piece index, for the bounding circles

  // The grid index (mutable: built lazily and once, under index_mutex_).
  mutable std::mutex index_mutex_;
  mutable std::atomic<bool> indexed_{false};
  mutable double cell_ = 4.0, inv_cell_ = 0.25;
  mutable bool allow_dense_ = true;  // finalize's choice, kept for a rebuild after a later add()
  mutable std::uint64_t mask_ = 0;
  mutable std::vector<Piece> pieces_;
  // Cell (x, y) lists every piece whose fat AABB overlaps the 3×3 cells around it, so that one
  // lookup answers any query of reach up to a cell. A cell's list is one contiguous run of items,
  // in ascending piece order, each carrying what the sensing tests read (no second lookup).
  struct Item {
    double cx, cy, radius;  // the piece's bounding circle
    double lo_x, lo_y, hi_x, hi_y;  // Box2D's fat AABB
    const b2Fixture* fixture;
    int piece;
  };
  struct CellRun {
    std::int64_t cx, cy;
    std::uint32_t begin, end;  // items of the cell
  };
  mutable std::vector<std::uint32_t> start_;  // hash bucket → first run (CSR)
  mutable std::vector<CellRun> runs_;
  mutable std::vector<Item> items_;
  // When the cells with pieces span a compact rectangle, cell (x, y) also finds its run directly:
  // dense_[(y − dense_y0_) · dense_w_ + (x − dense_x0_)] = {begin, end} of its items (one load
  // instead of the bucket's and the run's, each a cache miss of its own while robots stream by).
  mutable std::vector<std::array<std::uint32_t, 2>> dense_;
  mutable std::int64_t dense_x0_ = 0, dense_y0_ = 0, dense_w_ = 0, dense_h_ = 0;
};


}  // namespace swarmnav
