#pragma once
// The robots' Box2D mirror: each robot as a kinematic body, held where the engine's exact state
// says (float32, as Box2D stores it). The ray sensor casts against it when robots are to be seen
// (sensing.rays_hit_robots). Box2D stays inside spatial/: no b2 type here.
#include <array>
#include <memory>
#include <vector>

#include "swarmnav/vec2.hpp"

class b2World;
class b2Body;

namespace swarmnav {

class RobotBodies {
 public:
  RobotBodies();
  ~RobotBodies();
  RobotBodies(const RobotBodies&) = delete;
  RobotBodies& operator=(const RobotBodies&) = delete;

  /// Creates one kinematic circle per robot (row-major N×2 positions and velocities, N radii).
  /// cast_often: rays will be cast against the bodies (robots that see robots): the worlds then
  /// keep Box2D's tight boxes (metres), which such casts cross fewer of; otherwise the loose ones
  /// that bodies leave rarely (robot_bodies.cpp). Every body and every cast is the same either way.
  void create(const double* pos, const double* vel, const double* radius, int n, bool cast_often = false);
  /// Worlds the bodies are split over (0 before create); each can be synced on its own thread.
  int shards() const { return static_cast<int>(worlds_.size()); }
  /// Puts shard w's bodies at the given state and brings its broad phase up to date.
  void sync(int w, const double* pos, const double* vel);
  /// Where the bodies are, N×2 row-major (float32 widened); empty before create.
  std::vector<double> positions() const;
  /// Casts a ring of rays from `origin` (ray k along dirs[k], `length` long) against every body but
  /// robot `self`'s: fraction[k] = closest hit / length, or 2 when the ray hits no body. Shards whose
  /// bodies' box misses the ring's square are skipped. Read-only: safe from many threads between syncs.
  void castRing(const Vec2& origin, const Vec2* dirs, int rays, double length, int self, float* fraction) const;

 private:
  std::vector<std::unique_ptr<b2World>> worlds_;
  std::vector<b2Body*> bodies_;
  std::vector<float> body_radius_;
  std::vector<std::array<float, 4>> bounds_;  // per shard: min x, min y, max x, max y of its bodies
  int shard_ = 1;                              // bodies per shard (the last one may hold fewer)
  float unit_ = 1.0f;                          // the worlds' units per metre: a power of two
};

}  // namespace swarmnav
