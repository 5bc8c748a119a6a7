#include "obstacle_world.hpp"

#include <algorithm>

namespace swarmnav {
namespace {

/// Collects the piece index stored in each overlapping fixture's user data.
class GatherCallback final : public b2QueryCallback {
 public:
  explicit GatherCallback(std::vector<int>& out) : out_(out) {}
  bool ReportFixture(b2Fixture* fixture) override {
    out_.push_back(static_cast<int>(fixture->GetUserData().pointer));
    return true;
  }

 private:
  std::vector<int>& out_;
};

b2Vec2 toB2(const Vec2& v) { return b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())); }

}  // namespace

ObstacleWorld::ObstacleWorld() : world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  b2BodyDef def;
  def.type = b2_staticBody;
  body_ = world_->CreateBody(&def);
}

void ObstacleWorld::add(const ObstaclePiece& piece, int piece_index) {
  b2FixtureDef fd;
  fd.userData.pointer = static_cast<uintptr_t>(piece_index);
  b2CircleShape circle;
  b2PolygonShape polygon;
  if (piece.is_circle) {
    circle.m_p = toB2(piece.center);
    circle.m_radius = static_cast<float>(piece.radius);
    fd.shape = &circle;
  } else {
    b2Vec2 pts[b2_maxPolygonVertices];
    for (std::size_t k = 0; k < piece.points.size(); ++k) pts[k] = toB2(piece.points[k]);
    polygon.Set(pts, static_cast<int32>(piece.points.size()));
    fd.shape = &polygon;
  }
  if (static_cast<int>(fixtures_.size()) <= piece_index) fixtures_.resize(piece_index + 1, nullptr);
  fixtures_[piece_index] = body_->CreateFixture(&fd);
}

void ObstacleWorld::gather(const Vec2& c, double r, std::vector<int>& out) const {
  out.clear();
  if (fixtures_.empty()) return;
  b2AABB box;
  box.lowerBound = toB2(Vec2(c.x() - r, c.y() - r));
  box.upperBound = toB2(Vec2(c.x() + r, c.y() + r));
  GatherCallback cb(out);
  world_->QueryAABB(&cb, box);
  std::sort(out.begin(), out.end());
}

double ObstacleWorld::rayCast(const std::vector<int>& pieces, const Vec2& from, const Vec2& to) const {
  b2RayCastInput in;
  in.p1 = toB2(from);
  in.p2 = toB2(to);
  in.maxFraction = 1.0f;
  double best = 2.0;
  for (int k : pieces) {
    b2RayCastOutput hit;
    // Each piece is one child; keep the closest hit whatever the order (clip the ray as we go).
    if (fixtures_[k]->RayCast(&hit, in, 0) && hit.fraction < best) {
      best = hit.fraction;
      in.maxFraction = hit.fraction;
    }
  }
  return best;
}

}  // namespace swarmnav
