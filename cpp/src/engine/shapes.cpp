// Obstacle factories, validation before anything reaches Box2D, and exact signed distances.
#include "engine/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/errors.hpp"
#include "engine/shape_checks.hpp"

namespace swarmnav {

ObstacleDef ObstacleDef::circle(const Vec2& center, double radius, std::string name) {
  ObstacleDef d;
  d.kind = ObstacleKind::Circle;
  d.center = center;
  d.radius = radius;
  d.name = std::move(name);
  return d;
}

ObstacleDef ObstacleDef::box(const Vec2& center, const Vec2& size, double angle, std::string name) {
  const std::string who = name.empty() ? std::string("box") : name;
  // The index is not known here: the caller that adds the box to a world gives it.
  auto bad = [&](const char* field, const std::string& reason) {
    throw EngineError("obstacle", -1, field, reason, who + ": " + reason);
  };
  if (!std::isfinite(center.x()) || !std::isfinite(center.y())) bad("center", "centre must be finite");
  if (!std::isfinite(size.x()) || !std::isfinite(size.y())) bad("size", "size must be finite");
  if (!std::isfinite(angle)) bad("angle", "angle must be finite");
  if (size.x() < kMinFeature || size.y() < kMinFeature) {
    std::ostringstream s;
    s << "size must be at least " << kMinFeature << " m on each side (got " << size.x() << " x " << size.y() << ")";
    bad("size", s.str());
  }
  const Vec2 ax(std::cos(angle), std::sin(angle));
  const Vec2 ay = leftOf(ax);
  const Vec2 hx = ax * (size.x() / 2), hy = ay * (size.y() / 2);
  ObstacleDef d = polygon({center - hx - hy, center + hx - hy, center + hx + hy, center - hx + hy},
                          std::move(name));
  return d;
}

ObstacleDef ObstacleDef::polygon(std::vector<Vec2> points, std::string name) {
  ObstacleDef d;
  d.kind = ObstacleKind::Polygon;
  d.points = std::move(points);
  d.name = std::move(name);
  return d;
}

ObstacleDef ObstacleDef::wall(std::vector<Vec2> points, double thickness, std::string name) {
  ObstacleDef d;
  d.kind = ObstacleKind::Wall;
  d.points = std::move(points);
  d.thickness = thickness;
  d.name = std::move(name);
  return d;
}

double signedDistance(const ObstaclePiece& piece, const Vec2& p) {
  if (piece.is_circle) return (p - piece.center).norm() - piece.radius;
  // Convex CCW polygon: inside when behind every edge; outside, the nearest edge segment.
  const auto& v = piece.points;
  const std::size_t n = v.size();
  double max_side = -1e300;
  double min_out = 1e300;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[(k + 1) % n];
    const Vec2 e = b - a;
    const double len = e.norm();
    const Vec2 outward(e.y() / len, -e.x() / len);
    max_side = std::max(max_side, outward.dot(p - a));
    const double t = std::clamp((p - a).dot(e) / (len * len), 0.0, 1.0);
    min_out = std::min(min_out, (p - (a + t * e)).norm());
  }
  return max_side <= 0.0 ? max_side : min_out;
}

}  // namespace swarmnav
