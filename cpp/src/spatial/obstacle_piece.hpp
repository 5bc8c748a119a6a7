#pragma once
/// @file obstacle_piece.hpp
/// The unit the spatial indices store: one convex piece of a static obstacle (engine/shapes.hpp
/// cuts obstacle definitions into pieces).
#include <vector>

#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// One convex piece of an obstacle as the engine stores it (walls become several pieces).
struct ObstaclePiece {
  bool is_circle = false;
  Vec2 center{0.0, 0.0};     ///< circle centre
  double radius = 0.0;       ///< circle radius
  std::vector<Vec2> points;  ///< convex polygon, counter-clockwise
  int obstacle = 0;          ///< index of the ObstacleDef it came from
};

}  // namespace swarmnav
