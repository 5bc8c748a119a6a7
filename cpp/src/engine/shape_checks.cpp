#include "engine/shape_checks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/errors.hpp"

namespace swarmnav {
namespace {

std::string who(const ObstacleDef& d) {
  if (!d.name.empty()) return d.name;
  switch (d.kind) {
    case ObstacleKind::Circle: return "circle";
    case ObstacleKind::Polygon: return "polygon";
    case ObstacleKind::Wall: return "wall";
  }
  return "obstacle";
}

/// The obstacle's index is not known here: World::addObstacle adds it.
[[noreturn]] void fail(const ObstacleDef& d, const char* field, const std::string& reason) {
  throw EngineError("obstacle", -1, field, reason, who(d) + ": " + reason);
}

bool finitePoint(const Vec2& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::abs(p.x()) < kMaxCoordinate &&
         std::abs(p.y()) < kMaxCoordinate;
}

std::string str(const Vec2& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

void checkPoints(const ObstacleDef& d, bool closed) {
  for (std::size_t k = 0; k < d.points.size(); ++k)
    if (!finitePoint(d.points[k]))
      fail(d, "points", "point " + std::to_string(k) + " is not finite or beyond ±1e6 m");
  const std::size_t n = d.points.size();
  const std::size_t pairs = closed ? n : n - 1;
  for (std::size_t k = 0; k < pairs; ++k) {
    const Vec2& a = d.points[k];
    const Vec2& b = d.points[(k + 1) % n];
    if ((b - a).norm() < kMinPointGap)
      fail(d, "points", "points " + std::to_string(k) + " and " + std::to_string((k + 1) % n) +
                  " are closer than 5 mm: " + str(a) + ", " + str(b));
  }
}

/// Signed area ×2 of a closed polygon (positive when counter-clockwise).
double twiceArea(const std::vector<Vec2>& v) {
  double a = 0;
  for (std::size_t k = 0; k < v.size(); ++k) a += cross(v[k], v[(k + 1) % v.size()]);
  return a;
}

void checkConvex(const ObstacleDef& d) {
  const auto& v = d.points;
  const std::size_t n = v.size();
  const double orientation = twiceArea(v) >= 0 ? 1.0 : -1.0;
  double turning = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e1 = v[(k + 1) % n] - v[k];
    const Vec2 e2 = v[(k + 2) % n] - v[(k + 1) % n];
    const double c = orientation * cross(e1, e2);
    // Strict convexity with a tolerance: Box2D drops collinear points and asserts on slivers.
    if (c <= 1e-6 * e1.norm() * e2.norm())
      fail(d, "points", c < 0 ? "not convex (turns the other way at point " + std::to_string((k + 1) % n) + ")"
                    : "points " + std::to_string(k) + ", " + std::to_string((k + 1) % n) + ", " +
                          std::to_string((k + 2) % n) + " are collinear");
    turning += std::atan2(cross(e1, e2), e1.dot(e2));
  }
  // A star-shaped loop turns every vertex the same way but winds more than once.
  if (std::abs(std::abs(turning) - 2 * M_PI) > 1e-6) fail(d, "points", "self-intersecting");
}

}  // namespace

std::vector<ObstaclePiece> buildPieces(const ObstacleDef& d, int index);

void validateObstacle(const ObstacleDef& d) {
  switch (d.kind) {
    case ObstacleKind::Circle:
      if (!finitePoint(d.center)) fail(d, "center", "centre is not finite or beyond ±1e6 m");
      if (!std::isfinite(d.radius) || d.radius < kMinFeature / 2)
        fail(d, "radius", "radius must be finite and at least 0.005 m (got " + std::to_string(d.radius) + ")");
      return;
    case ObstacleKind::Polygon:
      if (d.points.size() < 3 || d.points.size() > 8)
        fail(d, "points", "a polygon needs 3 to 8 points (got " + std::to_string(d.points.size()) + ")");
      checkPoints(d, true);
      checkConvex(d);
      if (std::abs(twiceArea(d.points)) < 2 * kMinFeature * kMinFeature) fail(d, "points", "area is too small");
      return;
    case ObstacleKind::Wall:
      if (d.points.size() < 2)
        fail(d, "points", "a wall needs at least 2 points (got " + std::to_string(d.points.size()) + ")");
      if (!std::isfinite(d.thickness) || d.thickness < kMinFeature)
        fail(d, "thickness", "thickness must be finite and at least 0.01 m (got " + std::to_string(d.thickness) + ")");
      checkPoints(d, false);
      return;
  }
  fail(d, "kind", "unknown obstacle kind");
}

namespace {

/// Box2D stores float32: far from the origin a small polygon can collapse when rounded, and
/// Debian's Box2D then aborts. Check each piece as Box2D will see it.
void checkAsFloat(const ObstacleDef& d, const ObstaclePiece& piece) {
  if (piece.is_circle) return;
  ObstacleDef rounded = d;
  rounded.kind = ObstacleKind::Polygon;
  rounded.points.clear();
  for (const Vec2& p : piece.points)
    rounded.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  try {
    checkPoints(rounded, true);
    checkConvex(rounded);
  } catch (const EngineError& e) {
    double far = 0.0;
    for (const Vec2& p : piece.points) far = std::max({far, std::abs(p.x()), std::abs(p.y())});
    const float f = static_cast<float>(far);
    std::ostringstream why;
    why << "too small for its distance from the origin: Box2D stores shapes in float32, whose "
           "coordinates are " << (std::nextafter(f, INFINITY) - f) << " m apart at " << far
        << " m, and rounded the shape is degenerate (" << e.reason()
        << "); enlarge it or move it closer to the origin";
    fail(d, "", why.str());  // the whole shape: no one of its fields
  }
}

}  // namespace

std::vector<ObstaclePiece> toPieces(const ObstacleDef& d, int index) {
  std::vector<ObstaclePiece> pieces = buildPieces(d, index);
  for (const auto& piece : pieces) checkAsFloat(d, piece);
  return pieces;
}

std::vector<ObstaclePiece> buildPieces(const ObstacleDef& d, int index) {
  std::vector<ObstaclePiece> pieces;
  if (d.kind == ObstacleKind::Circle) {
    ObstaclePiece p;
    p.is_circle = true;
    p.center = d.center;
    p.radius = d.radius;
    p.obstacle = index;
    pieces.push_back(p);
  } else if (d.kind == ObstacleKind::Polygon) {
    ObstaclePiece p;
    p.points = d.points;
    if (twiceArea(p.points) < 0) std::reverse(p.points.begin(), p.points.end());
    p.obstacle = index;
    pieces.push_back(p);
  } else {
    // Each segment becomes a box, extended by half the thickness at both ends (square caps).
    const double h = d.thickness / 2;
    for (std::size_t k = 0; k + 1 < d.points.size(); ++k) {
      const Vec2 a = d.points[k], b = d.points[k + 1];
      const Vec2 along = (b - a).normalized();
      const Vec2 side = leftOf(along);
      const Vec2 a0 = a - along * h, b0 = b + along * h;
      ObstaclePiece p;
      p.points = {a0 - side * h, b0 - side * h, b0 + side * h, a0 + side * h};
      p.obstacle = index;
      pieces.push_back(p);
    }
  }
  return pieces;
}

}  // namespace swarmnav
