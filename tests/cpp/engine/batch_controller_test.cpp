// The batch controller seam: one decideAll per step after every robot was sensed, robot i's
// record at index i, its forces committed as a per-robot controller's would be; a throw leaves
// the step uncommitted.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/world.hpp"
#include "swarmnav/control/batch_controller.hpp"
#include "swarmnav/control/target_controller.hpp"

using namespace swarmnav;

namespace {

/// The target-only law for every robot at once; remembers what it was given.
class BatchTarget final : public BatchController {
 public:
  void decideAll(std::int64_t step, double time, Span<Perception> ps, Vec2* forces) override {
    steps.push_back(step);
    times.push_back(time);
    sizes.push_back(ps.size);
    for (std::size_t i = 0; i < ps.size; ++i) {
      positions.push_back(ps[i].position);
      forces[i] = clampNorm(ps[i].target - ps[i].position, 10.0) - 0.5 * ps[i].velocity;
    }
    if (throw_at == step) throw std::runtime_error("stop here");
  }
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  std::vector<std::size_t> sizes;
  std::vector<Vec2> positions;
  std::int64_t throw_at = -1;
};

void addRobots(World& w) {
  for (int i = 0; i < 5; ++i) {
    RobotDef r;
    r.position = Vec2(2.0 * i, 0.5 * i);
    r.target = Vec2(20.0, 3.0 - i);
    w.addRobot(r);
  }
}

}  // namespace

TEST(BatchController, SameTrajectoryAsThePerRobotControllerAtAnyThreadCount) {
  for (int threads : {1, 2}) {
    WorldDef def;
    def.threads = threads;
    World per_robot(def), batched(def);
    addRobots(per_robot);
    addRobots(batched);
    per_robot.setController(std::make_shared<TargetController>(10.0, 0.5));
    auto batch = std::make_shared<BatchTarget>();
    batched.setBatchController(batch);
    per_robot.step(200);
    batched.step(200);
    for (int k = 0; k < 10; ++k) {
      EXPECT_EQ(per_robot.positions()[k], batched.positions()[k]);
      EXPECT_EQ(per_robot.velocities()[k], batched.velocities()[k]);
    }
    ASSERT_EQ(batch->steps.size(), 200u);  // one call per step, for all five robots
    EXPECT_EQ(batch->steps.front(), 0);
    EXPECT_EQ(batch->steps.back(), 199);
    EXPECT_DOUBLE_EQ(batch->times.back(), 199 * 0.03);
    EXPECT_EQ(batch->sizes.back(), 5u);
    EXPECT_EQ(batched.eventNames(), std::vector<std::string>{"batch"});
  }
}

TEST(BatchController, RowIIsRobotI) {
  World w;
  addRobots(w);
  auto batch = std::make_shared<BatchTarget>();
  w.setBatchController(batch);
  w.step(1);
  for (int i = 0; i < 5; ++i) {  // the start positions, in robot order
    EXPECT_EQ(batch->positions[i].x(), 2.0 * i);
    EXPECT_EQ(batch->positions[i].y(), 0.5 * i);
  }
}

TEST(BatchController, AThrowLeavesTheStepUncommitted) {
  World w;
  addRobots(w);
  auto batch = std::make_shared<BatchTarget>();
  batch->throw_at = 3;
  w.setBatchController(batch);
  EXPECT_EQ(w.step(3), 3);
  const std::vector<double> before(w.positions(), w.positions() + 10);
  EXPECT_THROW(w.step(1), std::runtime_error);
  EXPECT_EQ(w.stepCount(), 3);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(w.positions()[k], before[k]);
  batch->throw_at = -1;  // the next step goes on from there
  EXPECT_EQ(w.step(1), 1);
  EXPECT_EQ(w.stepCount(), 4);
}

TEST(BatchController, SenseAllBetweenStepsChangesNothing) {
  // An observer that senses every robot between steps (a learning environment) must not change
  // the run: the step reuses what senseAll sensed, which is what it would have sensed itself.
  World plain, observed;
  addRobots(plain);
  addRobots(observed);
  plain.setController(std::make_shared<TargetController>(10.0, 0.5));
  observed.setController(std::make_shared<TargetController>(10.0, 0.5));
  plain.step(150);
  for (int k = 0; k < 150; ++k) {
    const auto& ps = observed.senseAll();
    ASSERT_EQ(ps.size(), 5u);
    EXPECT_EQ(ps[2].position.x(), observed.positions()[4]);  // robot 2's record, at the current state
    observed.step(1);
  }
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(plain.positions()[k], observed.positions()[k]);
    EXPECT_EQ(plain.velocities()[k], observed.velocities()[k]);
  }
}
