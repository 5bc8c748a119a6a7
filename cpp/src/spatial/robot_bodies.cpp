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

}  // namespace

RobotBodies::RobotBodies() = default;
RobotBodies::~RobotBodies() = default;

void RobotBodies::create(const double* pos, const double* vel, const double* radius, int n) {
  bodies_.resize(n);
  for (int i = 0; i < n; ++i) {
    if (i % kMirrorShard == 0) worlds_.push_back(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f)));
    b2BodyDef bd;
    bd.type = b2_kinematicBody;
    bd.position.Set(static_cast<float>(pos[2 * i]), static_cast<float>(pos[2 * i + 1]));
    bd.linearVelocity.Set(static_cast<float>(vel[2 * i]), static_cast<float>(vel[2 * i + 1]));
    bd.userData.pointer = static_cast<uintptr_t>(i);
    bodies_[i] = worlds_.back()->CreateBody(&bd);
    b2CircleShape shape;
    shape.m_radius = static_cast<float>(radius[i]);
    bodies_[i]->CreateFixture(&shape, 1.0f);
  }
}

void RobotBodies::sync(int w, const double* pos, const double* vel) {
  const int n = static_cast<int>(bodies_.size());
  const int lo = w * kMirrorShard, hi = std::min(n, lo + kMirrorShard);
  // Each body is put where its robot is (float32 of the exact state: no drift) with the
  // robot's velocity; a zero-length Step then brings the broad phase up to date. Cheaper
  // than letting Box2D integrate: no island per body, no profiling timers per island.
  for (int i = lo; i < hi; ++i) {
    bodies_[i]->SetTransform(b2Vec2(static_cast<float>(pos[2 * i]), static_cast<float>(pos[2 * i + 1])), 0.0f);
    bodies_[i]->SetLinearVelocity(b2Vec2(static_cast<float>(vel[2 * i]), static_cast<float>(vel[2 * i + 1])));
  }
  worlds_[w]->Step(0.0f, 1, 1);
}

std::vector<double> RobotBodies::positions() const {
  std::vector<double> out;
  out.reserve(2 * bodies_.size());
  for (const b2Body* b : bodies_) out.insert(out.end(), {b->GetPosition().x, b->GetPosition().y});
  return out;
}

}  // namespace swarmnav
