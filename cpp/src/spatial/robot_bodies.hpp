#pragma once
// The robots' Box2D mirror: each robot as a kinematic body, held where the engine's exact state
// says (float32, as Box2D stores it). Nothing reads it yet for sensing; it keeps the robots in the
// physics layer that a later ray sensor will query. Box2D stays inside spatial/: no b2 type here.
#include <memory>
#include <vector>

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
  void create(const double* pos, const double* vel, const double* radius, int n);
  /// Worlds the bodies are split over (0 before create); each can be synced on its own thread.
  int shards() const { return static_cast<int>(worlds_.size()); }
  /// Puts shard w's bodies at the given state and brings its broad phase up to date.
  void sync(int w, const double* pos, const double* vel);
  /// Where the bodies are, N×2 row-major (float32 widened); empty before create.
  std::vector<double> positions() const;

 private:
  std::vector<std::unique_ptr<b2World>> worlds_;
  std::vector<b2Body*> bodies_;
};

}  // namespace swarmnav
