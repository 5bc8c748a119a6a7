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

}  // namespace swarmnav
