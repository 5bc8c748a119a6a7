#include "engine/shape_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

/// A number in the short form the scenario messages use (%.4g / %.3g).
std::string num(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string str(const Vec2& p) { return "(" + num(p.x(), 3) + ", " + num(p.y(), 3) + ")"; }

std::string at(std::size_t k) { return "points[" + std::to_string(k) + "]"; }

void checkFinite(const ObstacleDef& d) {
  for (std::size_t k = 0; k < d.points.size(); ++k)
    if (!finitePoint(d.points[k])) fail(d, "points", at(k) + " is not finite or beyond ±1e6 m");
}

/// A wall's consecutive points: Box2D welds points closer than about 2.5 mm.
void checkWallGaps(const ObstacleDef& d) {
  for (std::size_t k = 0; k + 1 < d.points.size(); ++k) {
    const double gap = (d.points[k + 1] - d.points[k]).norm();
    if (gap < kMinPointGap)
      fail(d, "points", at(k) + " and " + at(k + 1) + " are " + num(gap, 4) +
                            " m apart; consecutive wall points must be at least " + num(kMinPointGap, 4) +
                            " m apart (Box2D welds points closer than about 2.5 mm)");
  }
}

/// Signed area ×2 of a closed polygon (positive when counter-clockwise).
double twiceArea(const std::vector<Vec2>& v) {
  double a = 0;
  for (std::size_t k = 0; k < v.size(); ++k) a += cross(v[k], v[(k + 1) % v.size()]);
  return a;
}

double orient(const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - a); }

bool onSegment(const Vec2& a, const Vec2& b, const Vec2& c) {  // c collinear with ab: within its box?
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= c.y() &&
         c.y() <= std::max(a.y(), b.y());
}

/// Closed segments p1p2 and q1q2 share a point (touching and collinear overlap count).
bool segmentsMeet(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2), d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  if ((d1 > 0) != (d2 > 0) && d1 != 0 && d2 != 0 && (d3 > 0) != (d4 > 0) && d3 != 0 && d4 != 0) return true;
  return (d1 == 0 && onSegment(q1, q2, p1)) || (d2 == 0 && onSegment(q1, q2, p2)) ||
         (d3 == 0 && onSegment(p1, p2, q1)) || (d4 == 0 && onSegment(p1, p2, q2));
}

/// Why Box2D could not take these points as a convex polygon, in this order: points closer than
/// 5 mm (any two), a point within 5 mm of the line through its neighbours, crossing edges, a
/// reflex point, a loop winding more than once, slivers. Either orientation is accepted.
void checkConvex(const ObstacleDef& d) {
  const auto& v = d.points;
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double gap = (v[j] - v[i]).norm();
      if (gap < kMinPointGap)
        fail(d, "points", at(i) + " and " + at(j) + " are " + num(gap, 4) + " m apart: points closer than " +
                              num(kMinPointGap, 4) + " m (5 mm) count as duplicates");
    }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& prev = v[(i + n - 1) % n];
    const Vec2 chord = v[(i + 1) % n] - prev;
    const double length = chord.norm();
    if (length == 0.0 || std::abs(cross(chord, v[i] - prev)) / length < kMinPointGap)
      fail(d, "points", at(i) + " " + str(v[i]) + " is collinear with its neighbours " + at((i + n - 1) % n) +
                            " and " + at((i + 1) % n) + ": remove it");
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // the closing edge is adjacent to edge 0
      if (segmentsMeet(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]))
        fail(d, "points", "the polygon is self-intersecting: edge " + std::to_string(i) + " crosses edge " +
                              std::to_string(j));
    }
  const double orientation = twiceArea(v) >= 0 ? 1.0 : -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e1 = v[k] - v[(k + n - 1) % n];
    const Vec2 e2 = v[(k + 1) % n] - v[k];
    if (orientation * cross(e1, e2) <= 0)
      fail(d, "points", "the polygon is not convex (it turns the other way at " + at(k) + " " + str(v[k]) +
                            "): split it into convex polygons");
  }
  double turning = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e1 = v[(k + 1) % n] - v[k];
    const Vec2 e2 = v[(k + 2) % n] - v[(k + 1) % n];
    // Strict convexity with a tolerance: Box2D drops collinear points and asserts on slivers.
    if (orientation * cross(e1, e2) <= 1e-6 * e1.norm() * e2.norm())
      fail(d, "points", at((k + 1) % n) + " " + str(v[(k + 1) % n]) + " is collinear with its neighbours " +
                            at(k) + " and " + at((k + 2) % n) + ": remove it");
    turning += std::atan2(cross(e1, e2), e1.dot(e2));
  }
  // A star-shaped loop turns every vertex the same way but winds more than once.
  if (std::abs(std::abs(turning) - 2 * M_PI) > 1e-6) fail(d, "points", "the polygon is self-intersecting");
}

}  // namespace

std::vector<ObstaclePiece> buildPieces(const ObstacleDef& d, int index);

void validateObstacle(const ObstacleDef& d) {
  switch (d.kind) {
    case ObstacleKind::Circle:
      if (!finitePoint(d.center)) fail(d, "center", "centre is not finite or beyond ±1e6 m");
      if (!std::isfinite(d.radius) || d.radius < kMinFeature / 2)
        fail(d, "radius", "radius must be finite and at least " + num(kMinFeature / 2, 4) + " m (got " +
                              num(d.radius, 4) + ")");
      return;
    case ObstacleKind::Polygon:
      if (d.points.size() < 3 || d.points.size() > 8)
        fail(d, "points", "a polygon needs 3 to 8 points (got " + std::to_string(d.points.size()) +
                              "); Box2D allows at most 8, split larger shapes into several polygons");
      checkFinite(d);
      checkConvex(d);
      if (std::abs(twiceArea(d.points)) < 2 * kMinFeature * kMinFeature) fail(d, "points", "area is too small");
      return;
    case ObstacleKind::Wall:
      if (d.points.size() < 2)
        fail(d, "points", "a wall needs at least 2 points (got " + std::to_string(d.points.size()) + ")");
      if (!std::isfinite(d.thickness) || d.thickness < kMinFeature)
        fail(d, "thickness", "thickness must be finite and at least " + num(kMinFeature, 4) + " m (got " +
                                 num(d.thickness, 4) + "): Box2D cannot build shapes thinner than 1 cm");
      checkFinite(d);
      checkWallGaps(d);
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
    checkFinite(rounded);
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
