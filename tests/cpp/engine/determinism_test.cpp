// Determinism (SPEC section 2): the result must not depend on the number of threads, bit for
// bit. A 300-robot crowd with obstacles and the paper controller, at 1, 2 and 4 threads.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "engine/shapes.hpp"
#include "swarmnav/control/paper_controller.hpp"
#include "engine/world.hpp"

using namespace swarmnav;

namespace {

struct SceneRun {
  std::vector<double> positions, velocities;
  std::vector<std::int64_t> arrivals;
  std::vector<CollisionEvent> collisions;
  std::vector<std::uint8_t> events;
  std::vector<PaperMemory> memories;
  int threads = 0;
};

SceneRun runScene(int threads, int steps) {
  WorldDef def;
  def.threads = threads;
  def.introspection = true;
  World w(def);
  w.addObstacle(ObstacleDef::box(Vec2(20, 0), Vec2(0.5, 14), 0.0));
  w.addObstacle(ObstacleDef::circle(Vec2(17, 10), 1.5));
  w.addObstacle(ObstacleDef::circle(Vec2(17, -10), 1.5));
  w.addObstacle(ObstacleDef::wall({Vec2(12, 14), Vec2(16, 18), Vec2(20, 18)}, 0.3));
  // 20 columns × 15 rows, spacing 1.5 m, centred on the origin; two groups with their own targets.
  for (int r = 0; r < 15; ++r)
    for (int c = 0; c < 20; ++c) {
      RobotDef rd;
      rd.position = Vec2(-14.25 + 1.5 * c, -10.5 + 1.5 * r);
      rd.group = r % 2;
      rd.target = rd.group == 0 ? Vec2(40, 0) : Vec2(40, 8);
      rd.goal_radius = 4.0;
      w.addRobot(rd);
    }
  w.checkStart();
  w.setController(std::make_shared<PaperController>());
  w.step(steps);
  SceneRun out;
  out.positions = w.framePositions();
  out.velocities = w.frameVelocities();
  out.arrivals = w.arrivalSteps();
  out.collisions = w.collisions();
  out.events = w.frameEvents();
  out.memories = w.memoriesOf<PaperMemory>();
  out.threads = w.threadCount();
  return out;
}

bool sameMemory(const PaperMemory& a, const PaperMemory& b) {
  return a.avoid_side == b.avoid_side && a.since_obstacle == b.since_obstacle && a.average_speed == b.average_speed &&
         a.best_goal_distance == b.best_goal_distance && a.since_progress == b.since_progress &&
         a.trapped == b.trapped && a.trap_goal_distance == b.trap_goal_distance &&
         a.trapped_time == b.trapped_time && a.arrived == b.arrived && a.time == b.time;
}

}  // namespace

TEST(Determinism, BitIdenticalAcrossThreadCounts) {
  const int steps = 300;
  const SceneRun one = runScene(1, steps);
  ASSERT_EQ(one.threads, 1);
  ASSERT_EQ(one.positions.size(), static_cast<std::size_t>(steps + 1) * 300 * 2);
  // The scene exercises what it should: robots met obstacles (event obstacle_near somewhere).
  bool obstacle_event = false;
  for (auto e : one.events) obstacle_event |= e == static_cast<std::uint8_t>(Event::ObstacleNear);
  EXPECT_TRUE(obstacle_event);
  for (int threads : {2, 4}) {
    SCOPED_TRACE(threads);
    const SceneRun other = runScene(threads, steps);
    EXPECT_EQ(other.threads, threads);
    EXPECT_TRUE(other.positions == one.positions);
    EXPECT_TRUE(other.velocities == one.velocities);
    EXPECT_EQ(other.arrivals, one.arrivals);
    EXPECT_EQ(other.events, one.events);
    ASSERT_EQ(other.collisions.size(), one.collisions.size());
    for (std::size_t k = 0; k < one.collisions.size(); ++k) {
      EXPECT_EQ(other.collisions[k].step, one.collisions[k].step);
      EXPECT_EQ(other.collisions[k].a, one.collisions[k].a);
      EXPECT_EQ(other.collisions[k].b, one.collisions[k].b);
      EXPECT_EQ(other.collisions[k].with_obstacle, one.collisions[k].with_obstacle);
    }
    ASSERT_EQ(other.memories.size(), one.memories.size());
    for (std::size_t i = 0; i < one.memories.size(); ++i) EXPECT_TRUE(sameMemory(other.memories[i], one.memories[i])) << i;
  }
}

// The same run twice in one process (thread-local scratch buffers, pools) is identical too.
TEST(Determinism, RepeatableInOneProcess) {
  const SceneRun a = runScene(2, 60);
  const SceneRun b = runScene(2, 60);
  EXPECT_TRUE(a.positions == b.positions);
}
