// World building, integration (SPEC section 2), speed clamp, arrival detection and the
// synchronous (order-independent) step. Every expected value below is derived by hand from the
// geometry or the integration rule, never read back from the engine.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "engine/shapes.hpp"
#include "swarmnav/control/paper_controller.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/paper_terms.hpp"

using namespace swarmnav;

namespace {

/// Returns the same force for every robot and every step.
class FixedForce final : public ControllerWithMemory<FixedForce, ClockMemory> {
 public:
  explicit FixedForce(const Vec2& f) : f_(f) {}
  Decision decide(const Perception& p, ClockMemory& memory) const {
    memory.time += p.dt;
    Decision d;
    d.force = f_;
    d.terms[int(PaperTerm::Target)] = f_;
    d.weights = {1.0, 0.0, 0.0, 0.0};
    return d;
  }
  std::vector<std::string> eventNames() const override { return {"fixed"}; }
  std::vector<TermInfo> terms() const override { return paperTerms(); }

 private:
  Vec2 f_;
};

Vec2 positionOf(const World& w, int i) { return Vec2(w.positions()[2 * i], w.positions()[2 * i + 1]); }
Vec2 velocityOf(const World& w, int i) { return Vec2(w.velocities()[2 * i], w.velocities()[2 * i + 1]); }

RobotDef robotAt(double x, double y, const Vec2& target = Vec2(30.0, 0.0)) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.target = target;
  return r;
}

}  // namespace

TEST(WorldBuild, CountsIndicesAndPieces) {
  World w;
  EXPECT_EQ(w.addObstacle(ObstacleDef::circle(Vec2(10, 0), 1.0)), 0);
  // A 3-point wall is two segments, hence two convex pieces.
  EXPECT_EQ(w.addObstacle(ObstacleDef::wall({Vec2(0, 5), Vec2(4, 5), Vec2(4, 9)}, 0.2)), 1);
  EXPECT_EQ(w.addObstacle(ObstacleDef::box(Vec2(-5, 0), Vec2(1, 2), 0.0, "crate")), 2);
  EXPECT_EQ(w.addRobot(robotAt(0, 0)), 0);
  EXPECT_EQ(w.addRobot(robotAt(0, -2)), 1);
  EXPECT_EQ(w.addRobot(robotAt(2, -2)), 2);

  EXPECT_EQ(w.obstacleCount(), 3);
  EXPECT_EQ(w.robotCount(), 3);
  const auto& pieces = w.obstaclePieces();
  ASSERT_EQ(pieces.size(), 4u);
  EXPECT_TRUE(pieces[0].is_circle);
  EXPECT_EQ(pieces[0].obstacle, 0);
  EXPECT_EQ(pieces[1].obstacle, 1);
  EXPECT_EQ(pieces[2].obstacle, 1);
  EXPECT_EQ(pieces[3].obstacle, 2);
  for (int k = 1; k < 4; ++k) {
    ASSERT_EQ(pieces[k].points.size(), 4u);
    // Counter-clockwise: positive signed area.
    double twice_area = 0;
    for (std::size_t v = 0; v < 4; ++v) twice_area += cross(pieces[k].points[v], pieces[k].points[(v + 1) % 4]);
    EXPECT_GT(twice_area, 0.0) << "piece " << k;
  }
  // Unnamed obstacles are named by index; given names are kept.
  EXPECT_EQ(w.obstacle(0).name, "obstacles[0]");
  EXPECT_EQ(w.obstacle(1).name, "obstacles[1]");
  EXPECT_EQ(w.obstacle(2).name, "crate");
  EXPECT_EQ(w.robot(1).position, Vec2(0, -2));
}

TEST(WorldBuild, WallPiecesHaveSquareCapsAndTheirThickness) {
  World w;
  w.addObstacle(ObstacleDef::wall({Vec2(0, 5), Vec2(4, 5), Vec2(4, 9)}, 0.2));
  const auto& pieces = w.obstaclePieces();
  ASSERT_EQ(pieces.size(), 2u);
  // First segment (0,5)→(4,5): the box x ∈ [−0.1, 4.1], y ∈ [4.9, 5.1].
  EXPECT_NEAR(signedDistance(pieces[0], Vec2(2, 5)), -0.1, 1e-12);
  EXPECT_NEAR(signedDistance(pieces[0], Vec2(2, 6)), 0.9, 1e-12);
  EXPECT_NEAR(signedDistance(pieces[0], Vec2(-1, 5)), 0.9, 1e-12);  // beyond the square cap at x = −0.1
  // Second segment (4,5)→(4,9): x ∈ [3.9, 4.1], y ∈ [4.9, 9.1].
  EXPECT_NEAR(signedDistance(pieces[1], Vec2(4, 7)), -0.1, 1e-12);
  EXPECT_NEAR(signedDistance(pieces[1], Vec2(5, 7)), 0.9, 1e-12);
  EXPECT_NEAR(signedDistance(pieces[1], Vec2(4, 10)), 0.9, 1e-12);
  // The corner is closed: the outer corner point (4.1, 4.9) lies on both pieces.
  EXPECT_NEAR(signedDistance(pieces[0], Vec2(4.1, 4.9)), 0.0, 1e-12);
  EXPECT_NEAR(signedDistance(pieces[1], Vec2(4.1, 4.9)), 0.0, 1e-12);
}

TEST(WorldBuild, SignedDistanceOfBoxAndCircleByHand) {
  World w;
  w.addObstacle(ObstacleDef::box(Vec2(3, 0), Vec2(0.5, 2), 0.0));
  w.addObstacle(ObstacleDef::circle(Vec2(0, 0), 1.0));
  // The same box given as 2 × 0.5 rotated by 90°.
  w.addObstacle(ObstacleDef::box(Vec2(3, 0), Vec2(2, 0.5), M_PI / 2));
  const auto& p = w.obstaclePieces();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(signedDistance(p[0], Vec2(0, 0)), 2.75, 1e-12);
  EXPECT_NEAR(signedDistance(p[0], Vec2(3, 0)), -0.25, 1e-12);
  EXPECT_NEAR(signedDistance(p[0], Vec2(4, 2)), 1.25, 1e-12);  // to the corner (3.25, 1): √(0.75² + 1²)
  EXPECT_NEAR(signedDistance(p[1], Vec2(3, 4)), 4.0, 1e-12);
  EXPECT_NEAR(signedDistance(p[1], Vec2(0.5, 0)), -0.5, 1e-12);
  EXPECT_NEAR(signedDistance(p[2], Vec2(0, 0)), 2.75, 1e-9);
  EXPECT_NEAR(signedDistance(p[2], Vec2(4, 2)), 1.25, 1e-9);
}

TEST(WorldBuild, InitialVelocityIsClampedToMaxSpeed) {
  World w;
  RobotDef r = robotAt(0, 0);
  r.velocity = Vec2(3, 4);  // 5 m/s
  r.max_speed = 2.0;
  w.addRobot(r);
  EXPECT_NEAR(velocityOf(w, 0).x(), 1.2, 1e-12);
  EXPECT_NEAR(velocityOf(w, 0).y(), 1.6, 1e-12);
}

TEST(WorldBuild, RecordingKeepsEveryKthFrameFromFrameZero) {
  WorldDef def;
  def.record_every = 2;
  World w(def);
  w.addRobot(robotAt(0, 0));
  w.addRobot(robotAt(0, 3));
  w.setController(std::make_shared<FixedForce>(Vec2(1, 0)));
  EXPECT_EQ(w.step(7), 7);
  // Frames at steps 0, 2, 4, 6.
  EXPECT_EQ(w.frameCount(), 4);
  EXPECT_EQ(w.framePositions().size(), 4u * 2 * 2);
  ASSERT_EQ(w.frameTimes().size(), 4u);
  EXPECT_NEAR(w.frameTimes()[3], 6 * 0.03, 1e-12);
  EXPECT_EQ(w.framePositions()[0], 0.0);
  EXPECT_EQ(w.framePositions()[3], 3.0);
  EXPECT_EQ(w.stepCount(), 7);
  EXPECT_NEAR(w.time(), 7 * 0.03, 1e-12);
}

TEST(WorldStep, KeepGoingStopsTheRun) {
  World w;
  w.addRobot(robotAt(0, 0));
  int calls = 0;
  EXPECT_EQ(w.step(10, [&] { return ++calls <= 3; }), 3);
  EXPECT_EQ(w.stepCount(), 3);
}

// SPEC 2: p ← clamp(p + u·dt, v_max); q ← q + p·dt. From rest with a constant u, the speed after
// k steps is min(k·|u|·dt, v_max) along u and the position is the sum of the velocities × dt.
TEST(WorldStep, SemiImplicitEulerByHand) {
  WorldDef def;
  def.dt = 0.03;
  World w(def);
  RobotDef r = robotAt(0, 0);
  r.max_speed = 2.0;
  w.addRobot(r);
  const Vec2 u(3, 4);  // |u| = 5: 0.15 m/s per step, saturates after step 14
  w.setController(std::make_shared<FixedForce>(u));
  const Vec2 dir = u / 5.0;
  Vec2 q(0, 0);
  for (int k = 1; k <= 40; ++k) {
    w.step(1);
    const double speed = std::min(k * 5.0 * 0.03, 2.0);
    const Vec2 v = dir * speed;
    q += v * 0.03;
    ASSERT_NEAR(velocityOf(w, 0).x(), v.x(), 1e-12) << "step " << k;
    ASSERT_NEAR(velocityOf(w, 0).y(), v.y(), 1e-12) << "step " << k;
    ASSERT_NEAR(positionOf(w, 0).x(), q.x(), 1e-12) << "step " << k;
    ASSERT_NEAR(positionOf(w, 0).y(), q.y(), 1e-12) << "step " << k;
  }
}

TEST(WorldStep, SpeedNeverExceedsMaxSpeed) {
  World w;
  const double limits[3] = {0.5, 1.0, 2.0};
  for (int i = 0; i < 3; ++i) {
    RobotDef r = robotAt(0, 5.0 * i);
    r.max_speed = limits[i];
    w.addRobot(r);
  }
  w.setController(std::make_shared<FixedForce>(Vec2(1000, -700)));
  for (int k = 0; k < 200; ++k) {
    w.step(1);
    for (int i = 0; i < 3; ++i) {
      const double s = velocityOf(w, i).norm();
      ASSERT_LE(s, limits[i] * (1 + 1e-12)) << "robot " << i << " step " << k + 1;
      ASSERT_NEAR(s, limits[i], 1e-12) << "robot " << i << " step " << k + 1;
    }
  }
}

// A huge but finite force must still give max speed along the force. clampNorm computes
// v.norm() as sqrt(x² + y²), which overflows to inf for |v| > ~1e154, and then v·(limit/inf) = 0.
TEST(WorldStep, HugeFiniteForceGivesMaxSpeedAlongIt) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.setController(std::make_shared<FixedForce>(Vec2(1e200, 0)));
  w.step(1);
  EXPECT_NEAR(velocityOf(w, 0).x(), 2.0, 1e-12);
  EXPECT_NEAR(velocityOf(w, 0).y(), 0.0, 1e-12);
}

// Arrival is the first step after which ‖q − target‖ ≤ goal_radius (SPEC 5).
TEST(WorldMonitor, ArrivalAtTheStepComputedByHand) {
  World w;
  // Robot 0 already moves at max speed 2 m/s: q_k = 0.06·k; it needs q ≥ 8 (target 10, radius 2):
  // k = 133 gives 7.98, k = 134 gives 8.04.
  RobotDef a = robotAt(0, 0, Vec2(10, 0));
  a.velocity = Vec2(2, 0);
  w.addRobot(a);
  // Robot 1 starts at rest with u = 1 m/s²: v_k = 0.03·k up to k = 66 (1.98), then 2 m/s.
  // q_66 = 0.0009·(1 + … + 66) = 1.9899; q_{66+m} = 1.9899 + 0.06·m ≥ 8 ⇒ m = 101 ⇒ k = 167.
  w.addRobot(robotAt(0, 10, Vec2(10, 10)));
  w.setController(std::make_shared<FixedForce>(Vec2(1, 0)));
  w.step(133);
  EXPECT_EQ(w.arrivalSteps()[0], -1);
  EXPECT_EQ(w.outcome().arrived, 0);
  w.step(1);
  EXPECT_EQ(w.arrivalSteps()[0], 134);
  EXPECT_EQ(w.outcome().arrived, 1);
  w.step(166 - 134);
  EXPECT_EQ(w.arrivalSteps()[1], -1);
  w.step(1);
  EXPECT_EQ(w.arrivalSteps()[1], 167);
  // Both have driven through and past the goal by now: arrival is latched.
  w.step(200);
  EXPECT_GT((positionOf(w, 0) - Vec2(10, 0)).norm(), 2.0);
  EXPECT_EQ(w.arrivalSteps()[0], 134);
  EXPECT_EQ(w.arrivalSteps()[1], 167);
  EXPECT_EQ(w.outcome().arrived, 2);
}

TEST(WorldMonitor, RobotStartingInsideItsGoalArrivesAtStepZero) {
  World w;
  w.addRobot(robotAt(0, 0, Vec2(1, 0)));
  w.step(1);
  EXPECT_EQ(w.arrivalSteps()[0], 0);
}

// SPEC 2: the result must not depend on the order in which robots are processed. Reversing the
// creation order must give bit-identical trajectories robot by robot.
TEST(WorldStep, ReversedCreationOrderGivesBitIdenticalTrajectories) {
  std::vector<RobotDef> defs;
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 3; ++r) defs.push_back(robotAt(2.0 * c, 2.0 * r - 2.0, Vec2(14, 0)));
  auto build = [&](World& w, bool reversed) {
    w.addObstacle(ObstacleDef::box(Vec2(7, 0.5), Vec2(0.5, 4), 0.0));
    w.addObstacle(ObstacleDef::circle(Vec2(10, -3), 1.0));
    const int n = static_cast<int>(defs.size());
    for (int i = 0; i < n; ++i) w.addRobot(defs[reversed ? n - 1 - i : i]);
    w.setController(std::make_shared<PaperController>());
  };
  World a, b;
  build(a, false);
  build(b, true);
  a.step(300);
  b.step(300);
  const int n = static_cast<int>(defs.size());
  for (int i = 0; i < n; ++i) {
    const int j = n - 1 - i;
    EXPECT_EQ(a.positions()[2 * i], b.positions()[2 * j]) << "robot " << i;
    EXPECT_EQ(a.positions()[2 * i + 1], b.positions()[2 * j + 1]) << "robot " << i;
    EXPECT_EQ(a.velocities()[2 * i], b.velocities()[2 * j]) << "robot " << i;
    EXPECT_EQ(a.velocities()[2 * i + 1], b.velocities()[2 * j + 1]) << "robot " << i;
    EXPECT_EQ(a.arrivalSteps()[i], b.arrivalSteps()[j]) << "robot " << i;
  }
  // And the robots did move (the test is not vacuous).
  EXPECT_GT(a.positions()[0], 5.0);
  EXPECT_EQ(a.outcome().robot_robot_collisions, b.outcome().robot_robot_collisions);
  EXPECT_EQ(a.outcome().robot_obstacle_collisions, b.outcome().robot_obstacle_collisions);
}

TEST(WorldBuild, AddingAfterTheFirstStepIsALogicError) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.step(1);
  EXPECT_THROW(w.addRobot(robotAt(5, 5)), std::logic_error);
  EXPECT_THROW(w.addObstacle(ObstacleDef::circle(Vec2(9, 9), 1.0)), std::logic_error);
  EXPECT_EQ(w.robotCount(), 1);
  EXPECT_EQ(w.obstacleCount(), 0);
  EXPECT_EQ(w.step(1), 1);  // the world is still usable
}
