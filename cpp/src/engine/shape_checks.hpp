#pragma once
// Shape validation that must run before Box2D sees a shape: Debian's Box2D aborts the process
// on degenerate polygons and silently replaces non-convex ones by their hull.
#include <vector>

#include "engine/shapes.hpp"

namespace swarmnav {

constexpr double kMinFeature = 0.01;     ///< smallest box side / wall thickness, m
constexpr double kMinPointGap = 0.005;   ///< Box2D welds points closer than ~2.5 mm; be stricter
constexpr double kMaxCoordinate = 1e6;   ///< Box2D stores float32: beyond this, precision is gone

/// Throws std::invalid_argument("<name>: <reason>") unless the obstacle is buildable.
void validateObstacle(const ObstacleDef& def);

/// Splits a valid obstacle into convex pieces (CCW polygons or circles).
std::vector<ObstaclePiece> toPieces(const ObstacleDef& def, int index);

}  // namespace swarmnav
