#pragma once
// The Box2D adapter for static obstacles: a Box2D world that holds the obstacles only, so that
// ray casts never pay for robots. Read-only after building: safe to query from many threads.
#include <box2d/box2d.h>

#include <memory>
#include <vector>

#include "swarmnav/obstacle.hpp"

namespace swarmnav {

class ObstacleWorld {
 public:
  ObstacleWorld();
  /// Adds one convex piece as a fixture of a static body; the piece must be valid.
  void add(const ObstaclePiece& piece, int piece_index);
  bool empty() const { return fixtures_.empty(); }

  /// Indices of the pieces whose bounding box overlaps the square of half-size r around c,
  /// sorted ascending so that results never depend on Box2D's tree order.
  void gather(const Vec2& c, double r, std::vector<int>& out) const;

  /// Closest hit of the segment from→to against the given pieces.
  /// @return the fraction of the segment at the hit, or a value > 1 when nothing is hit.
  double rayCast(const std::vector<int>& pieces, const Vec2& from, const Vec2& to) const;

 private:
  std::unique_ptr<b2World> world_;
  b2Body* body_ = nullptr;
  std::vector<b2Fixture*> fixtures_;  // by piece index
};

}  // namespace swarmnav
