#pragma once
/// @file shapes.hpp
/// Static obstacle definitions (SPEC section 6), validated by the world before use.
#include <string>
#include <vector>

#include "spatial/obstacle_piece.hpp"
#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// The shape kinds of the scenario format; a box is a polygon of four corners.
enum class ObstacleKind { Circle, Polygon, Wall };

/// Definition of one static obstacle. The world copies it; it keeps no reference.
struct ObstacleDef {
  ObstacleKind kind = ObstacleKind::Circle;
  Vec2 center{0.0, 0.0};     ///< circle centre, m
  double radius = 1.0;       ///< circle radius, m
  std::vector<Vec2> points;  ///< polygon vertices (3–8, convex) or wall polyline (≥ 2), m
  double thickness = 0.2;    ///< wall thickness, m
  std::string name;          ///< how errors name it, e.g. "obstacles[3] (wall)"

  /// A circle obstacle.
  static ObstacleDef circle(const Vec2& center, double radius, std::string name = {});
  /// A rectangle of size (w, h) centred on `center`, rotated by `angle` radians.
  /// @throws EngineError("obstacle", −1, "center" / "size" / "angle", ...) for a non-finite value or
  /// a side under kMinFeature (the caller that adds it to a world knows its index).
  static ObstacleDef box(const Vec2& center, const Vec2& size, double angle, std::string name = {});
  /// A convex polygon (either orientation).
  static ObstacleDef polygon(std::vector<Vec2> points, std::string name = {});
  /// A thick polyline; each segment is a box with square caps so corners close.
  static ObstacleDef wall(std::vector<Vec2> points, double thickness, std::string name = {});
};

/// Signed distance from point p to the piece's surface (negative inside), m.
double signedDistance(const ObstaclePiece& piece, const Vec2& p);

}  // namespace swarmnav
