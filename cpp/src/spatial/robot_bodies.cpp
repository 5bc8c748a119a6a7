#include "spatial/robot_bodies.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cstdint>

namespace swarmnav {
namespace {

/// Robots per Box2D world of the kinematic mirror. Kinematic bodies never interact (no contacts),
/// so splitting them over several worlds changes no body; small worlds keep each broad-phase tree
/// small (cheap proxy moves) and step in parallel.
constexpr int kMirrorShard = 128;  // 64: 2 % faster at 1e4 robots, 40 MB more at 1e5; 256: 2 % slower
/// Small crowds are split into at least 8 shards (of at least 16 bodies): their commit is mostly
/// the mirror, and one shard of 100 bodies would leave a second thread nothing to do.
constexpr int kMinShards = 8, kMinShard = 16;
/// Very large crowds in shards of 8,192: each Box2D world carves its bodies, fixtures, shapes and
/// proxies from 16 KB chunks of its own, so small worlds waste memory (at 10^6 robots, peak RSS
/// 74 MB below shards of 512, and 15 MB below shards of 2,048); a deeper tree costs little now
/// that bodies are rarely re-inserted (kLooseUnit below).
constexpr int kLargeCrowd = 200000, kLargeShard = 8192;
/// Unless rays are cast against them, the mirror's Box2D worlds measure in units of 32 m. Box2D
/// grows each body's box in its tree by a fixed 0.1 unit and re-inserts the body once it leaves
/// that box: in metres a robot left it every step or two; in 32 m units the margin is 3.2 m (1.5 %
/// fewer instructions on the standard scene than 8 m units, whose 0.8 m margin a robot left every
/// few steps; 64 m units cost more again: each re-insertion then meets many more loose boxes). A
/// power of two scales float32 exactly, so every body and box is the one the metre world would
/// give, and so would every ray cast fraction but that of a ray shorter than 11 mm (|r|² below
/// Box2D's epsilon in these units; the test casts rays of 0.5 m and more). Robots that see robots
/// cast 32 rays a step through the tree, and its loose boxes would cost them more than the
/// re-insertions: metres then, and no ray is ever cast in these units.
constexpr float kLooseUnit = 0.03125f;
b2Vec2 toMirror(double x, double y, float unit) {
  return b2Vec2(static_cast<float>(x) * unit, static_cast<float>(y) * unit);
}

/// The closest hit of a ray among the bodies, skipping the robot that casts it.
struct ClosestBody : b2RayCastCallback {
  explicit ClosestBody(int self) : self(static_cast<uintptr_t>(self)) {}
  float ReportFixture(b2Fixture* f, const b2Vec2&, const b2Vec2&, float fraction) override {
    if (f->GetBody()->GetUserData().pointer == self) return -1.0f;  // its own body: ignore
    best = std::min(best, fraction);
    return fraction;  // clip: only closer hits are reported next, in whatever order
  }
  uintptr_t self;
  float best = 2.0f;
};

}  // namespace

RobotBodies::RobotBodies() = default;
RobotBodies::~RobotBodies() = default;

void RobotBodies::create(const double* pos, const double* vel, const double* radius, int n, bool cast_often) {
  unit_ = cast_often ? 1.0f : kLooseUnit;
  bodies_.resize(n);
  shard_ = n > kLargeCrowd ? kLargeShard : std::clamp(n / kMinShards, kMinShard, kMirrorShard);
  for (int i = 0; i < n; ++i) {
    if (i % shard_ == 0) {
      worlds_.push_back(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f)));
      // No force ever acts on these bodies: Step need not walk every body to clear them.
      worlds_.back()->SetAutoClearForces(false);
    }
    b2BodyDef bd;
    bd.type = b2_kinematicBody;
    bd.position = toMirror(pos[2 * i], pos[2 * i + 1], unit_);
    bd.linearVelocity = toMirror(vel[2 * i], vel[2 * i + 1], unit_);
    bd.userData.pointer = static_cast<uintptr_t>(i);
    bodies_[i] = worlds_.back()->CreateBody(&bd);
    b2CircleShape shape;
    shape.m_radius = static_cast<float>(radius[i]) * unit_;
    bodies_[i]->CreateFixture(&shape, 1.0f);
    body_radius_.push_back(shape.m_radius);
  }
  bounds_.resize(worlds_.size());
  for (std::size_t w = 0; w < worlds_.size(); ++w) sync(static_cast<int>(w), pos, vel);
}

void RobotBodies::sync(int w, const double* pos, const double* vel) {
  const int n = static_cast<int>(bodies_.size());
  const int lo = w * shard_, hi = std::min(n, lo + shard_);
  // Each body is put where its robot is (float32 of the exact state: no drift) with the
  // robot's velocity; a zero-length Step then brings the broad phase up to date. Cheaper
  // than letting Box2D integrate: no island per body, no profiling timers per island.
  std::array<float, 4> box{1e30f, 1e30f, -1e30f, -1e30f};
  for (int i = lo; i < hi; ++i) {
    const b2Vec2 at = toMirror(pos[2 * i], pos[2 * i + 1], unit_);
    bodies_[i]->SetTransform(at, 0.0f);
    bodies_[i]->SetLinearVelocity(toMirror(vel[2 * i], vel[2 * i + 1], unit_));
    const float r = body_radius_[i] * 1.001f + 1e-4f * unit_;  // a little wide: float rounding
    box = {std::min(box[0], at.x - r), std::min(box[1], at.y - r), std::max(box[2], at.x + r), std::max(box[3], at.y + r)};
  }
  bounds_[w] = box;
  worlds_[w]->Step(0.0f, 1, 1);
}

void RobotBodies::castRing(const Vec2& origin, const Vec2* dirs, int rays, double length, int self,
                           float* fraction) const {
  for (int k = 0; k < rays; ++k) fraction[k] = 2.0f;
  const b2Vec2 lo = toMirror(origin.x() - length, origin.y() - length, unit_),
               hi = toMirror(origin.x() + length, origin.y() + length, unit_);
  const float lx = lo.x, ly = lo.y, hx = hi.x, hy = hi.y;
  const b2Vec2 from = toMirror(origin.x(), origin.y(), unit_);
  for (std::size_t w = 0; w < worlds_.size(); ++w) {
    const auto& b = bounds_[w];
    if (b[0] > hx || b[1] > hy || b[2] < lx || b[3] < ly) continue;  // no body of this shard within reach
    for (int k = 0; k < rays; ++k) {
      const Vec2 end = origin + dirs[k] * length;
      ClosestBody hit(self);
      worlds_[w]->RayCast(&hit, from, toMirror(end.x(), end.y(), unit_));
      fraction[k] = std::min(fraction[k], hit.best);
    }
  }
}

std::vector<double> RobotBodies::positions() const {
  std::vector<double> out;
  out.reserve(2 * bodies_.size());
  for (const b2Body* b : bodies_) out.insert(out.end(), {b->GetPosition().x / unit_, b->GetPosition().y / unit_});
  return out;
}

}  // namespace swarmnav
