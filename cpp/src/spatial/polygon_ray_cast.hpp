#pragma once
// Box2D's b2PolygonShape::RayCast (2.4.1) for many rays from one start: the same float operations
// in the same order, so the same answer bit for bit (the build keeps -ffp-contract=off, as
// Box2D's own), with the start moved into the polygon's frame once instead of once per ray and
// no virtual call. A ring of range rays casts some 3 rays a step against each piece it meets.
// spatial_index_test checks it against Box2D's own RayCast, ray by ray.
#include <box2d/box2d.h>

namespace swarmnav {

class PolygonRayCaster {
 public:
  /// Rays from p1 (world frame, float as Box2D takes it) against `shape` placed by `xf`.
  PolygonRayCaster(const b2PolygonShape& shape, const b2Transform& xf, const b2Vec2& p1)
      : shape_(&shape), xf_(xf), p1_(b2MulT(xf.q, p1 - xf.p)) {
    // Each side's numerator depends on the start alone: worked out once, not once per ray.
    for (int i = 0; i < shape.m_count; ++i) numerator_[i] = b2Dot(shape.m_normals[i], shape.m_vertices[i] - p1_);
  }
  PolygonRayCaster() = default;  // casts nothing until assigned

  /// What shape.RayCast(p1 → p2, max_fraction) answers: true and the fraction of the closest
  /// hit when the segment enters the polygon. (Box2D's hit normal is not worked out.)
  bool cast(const b2Vec2& p2, float max_fraction, float& fraction) const {
    const b2Vec2 d = b2MulT(xf_.q, p2 - xf_.p) - p1_;
    float lower = 0.0f, upper = max_fraction;
    int index = -1;
    for (int i = 0; i < shape_->m_count; ++i) {
      const float numerator = numerator_[i];
      const float denominator = b2Dot(shape_->m_normals[i], d);
      if (denominator == 0.0f) {
        if (numerator < 0.0f) return false;  // parallel to this side and outside it
      } else if (denominator < 0.0f && numerator < lower * denominator) {
        lower = numerator / denominator;  // the segment enters this half-plane
        index = i;
      } else if (denominator > 0.0f && numerator < upper * denominator) {
        upper = numerator / denominator;  // the segment leaves this half-plane
      }
      if (upper < lower) return false;
    }
    if (index < 0) return false;
    fraction = lower;
    return true;
  }

 private:
  const b2PolygonShape* shape_ = nullptr;
  b2Transform xf_{b2Vec2(0.0f, 0.0f), b2Rot(0.0f)};
  b2Vec2 p1_{0.0f, 0.0f};  // the start in the polygon's frame
  float numerator_[b2_maxPolygonVertices] = {};  // side i: b2Dot(normal i, vertex i − p1_)
};

/// One piece's casts from one start: PolygonRayCaster for a polygon, Box2D's own RayCast for
/// anything else. Set up at the first cast, so that a piece no ray reaches costs nothing.
class PieceRayCaster {
 public:
  PieceRayCaster(const b2Fixture& fixture, const b2Vec2& p1) : fixture_(fixture), p1_(p1) {}

  /// What fixture.RayCast(p1 → p2, max_fraction) answers: true and the hit's fraction on a hit.
  bool cast(const b2Vec2& p2, float max_fraction, float& fraction) {
    if (!set_up_) {
      set_up_ = true;
      is_polygon_ = fixture_.GetType() == b2Shape::e_polygon;
      if (is_polygon_)
        polygon_ = PolygonRayCaster(*static_cast<const b2PolygonShape*>(fixture_.GetShape()), fixture_.GetBody()->GetTransform(), p1_);
    }
    if (is_polygon_) return polygon_.cast(p2, max_fraction, fraction);
    b2RayCastInput in;
    in.p1 = p1_, in.p2 = p2, in.maxFraction = max_fraction;
    b2RayCastOutput out;
    if (!fixture_.RayCast(&out, in, 0)) return false;
    fraction = out.fraction;
    return true;
  }

 private:
  const b2Fixture& fixture_;
  b2Vec2 p1_;
  bool set_up_ = false, is_polygon_ = false;
  PolygonRayCaster polygon_;
};

}  // namespace swarmnav
