#pragma once
// The Box2D adapter for static obstacles: a Box2D world that holds the obstacles only, so that
// ray casts never pay for robots. Box2D keeps the shapes and does every exact ray cast; in front
// of it sits a static hashed grid of the pieces, built once, that answers "which pieces are near"
// without walking Box2D's tree, and a conservative bounding-circle test that skips the ray casts
// that cannot hit. Read-only after finalize(): safe to query from many threads.
#include <box2d/box2d.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "swarmnav/obstacle.hpp"

namespace swarmnav {

class ObstacleWorld {
 public:
  ObstacleWorld();
  /// Adds one convex piece as a fixture of a static body; the piece must be valid.
  void add(const ObstaclePiece& piece, int piece_index);
  bool empty() const { return fixtures_.empty(); }
  int size() const { return static_cast<int>(fixtures_.size()); }

  /// Builds the static grid of pieces with square cells of side `cell` (m). Called by the world
  /// before its first step; a query before that builds it with a default cell (thread-safe).
  void finalize(double cell);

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

  /// Whether the segment from→to hits any of the given pieces (same answer as rayCast(...) <= 1).
  bool blocked(const std::vector<int>& pieces, const Vec2& from, const Vec2& to) const;

  /// The ring of range rays: for every k, the ray from→from + dirs[k]·length is cast exactly as
  /// rayCast(pieces, from, from + dirs[k]·length) would; hit(k, fraction) is called, in ray order,
  /// for each ray that hits (fraction ≤ 1). dirs must be unit vectors.
  template <class F>
  void castRing(const std::vector<int>& pieces, const Vec2& from, const Vec2* dirs, int rays, double length,
                F&& hit) const;

  /// Slack for comparing double geometry with Box2D's float geometry: far larger than float
  /// rounding at the given coordinate magnitude (relative 6e-8), so that every test stays conservative.
  static double slack(double magnitude) { return 1e-4 + 4e-6 * magnitude; }

 private:
  struct Piece {
    b2Fixture* fixture = nullptr;
    b2AABB fat;               // Box2D's broad-phase box, as the tree stores it
    double cx = 0, cy = 0;    // bounding circle centre
    double radius = 0;        // bounding circle radius (exact geometry, no margin)
    double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;  // the fat AABB in double
    std::int64_t cell_x0 = 0, cell_y0 = 0;          // its lowest grid cell
  };

  void ensureIndex() const;
  void buildIndex(double cell) const;
  /// Calls f(piece) for every piece registered in a cell overlapping [x0,x1]×[y0,y1], each once.
  template <class F>
  void forEachInRect(double x0, double y0, double x1, double y1, F&& f) const;
  std::int64_t cellOf(double v) const { return static_cast<std::int64_t>(std::floor(v * inv_cell_)); }
  std::uint32_t bucket(std::int64_t x, std::int64_t y) const {
    const std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::uint32_t>((h ^ (h >> 29)) & mask_);
  }
  /// Whether a segment from→to could hit piece k (conservative: false only when it surely cannot).
  bool mayHit(int k, const Vec2& from, const Vec2& to) const;

  std::unique_ptr<b2World> world_;
  b2Body* body_ = nullptr;
  std::vector<b2Fixture*> fixtures_;  // by piece index
  std::vector<ObstaclePiece> shapes_;  // by piece index, for the bounding circles

  // The grid index (mutable: built lazily and once, under index_mutex_).
  mutable std::mutex index_mutex_;
  mutable std::atomic<bool> indexed_{false};
  mutable double cell_ = 4.0, inv_cell_ = 0.25;
  mutable std::uint64_t mask_ = 0;
  mutable std::vector<Piece> pieces_;
  struct Entry {
    std::int64_t cx, cy;
    int piece;
  };
  mutable std::vector<std::uint32_t> start_;  // bucket → first entry (CSR)
  mutable std::vector<Entry> entries_;
};

template <class F>
void ObstacleWorld::castRing(const std::vector<int>& pieces, const Vec2& from, const Vec2* dirs, int rays,
                             double length, F&& hit) const {
  if (pieces.empty()) return;
  ensureIndex();
  // Each piece relative to the ray origin, with the reach of its bounding circle plus slack.
  struct Near {
    double vx, vy, reach;
    const b2Fixture* fixture;
  };
  constexpr int kStack = 32;
  Near stack[kStack];
  std::vector<Near> heap;
  Near* near = stack;
  if (pieces.size() > kStack) {
    heap.resize(pieces.size());
    near = heap.data();
  }
  const double base = std::abs(from.x()) + std::abs(from.y()) + length;
  int count = 0;
  for (int k : pieces) {
    const Piece& p = pieces_[k];
    near[count++] = {p.cx - from.x(), p.cy - from.y(), p.radius + slack(base + p.radius), p.fixture};
  }
  b2RayCastInput in;
  in.p1.Set(static_cast<float>(from.x()), static_cast<float>(from.y()));
  for (int r = 0; r < rays; ++r) {
    const Vec2 to = from + dirs[r] * length;
    const double dx = dirs[r].x(), dy = dirs[r].y();
    in.p2.Set(static_cast<float>(to.x()), static_cast<float>(to.y()));
    in.maxFraction = 1.0f;
    double best = 2.0;
    for (int q = 0; q < count; ++q) {
      const Near& n = near[q];
      const double along = n.vx * dx + n.vy * dy;
      if (along < -n.reach || along > length + n.reach) continue;
      const double across = n.vx * dy - n.vy * dx;
      if (std::abs(across) > n.reach) continue;  // Box2D would report no hit: skipping changes nothing
      b2RayCastOutput out;
      // Pieces in ascending order, the ray clipped at each closer hit: as rayCast does.
      if (n.fixture->RayCast(&out, in, 0) && out.fraction < best) {
        best = out.fraction;
        in.maxFraction = out.fraction;
      }
    }
    if (best <= 1.0) hit(r, best);
  }
}

}  // namespace swarmnav
