// Monitoring (SPEC section 5): collision onsets counted by the engine itself (Box2D kinematic
// bodies make no contacts), once per pair per onset, and the minimum clearances.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/paper_terms.hpp"

using namespace swarmnav;

namespace {

/// Steers each robot to a desired velocity v(step, own perception): u = (v_des − p)/dt.
/// The controller keeps its own step counter in the robot's memory (ClockMemory::time).
class ScriptedVelocity final : public ControllerWithMemory<ScriptedVelocity, ClockMemory> {
 public:
  using Script = std::function<Vec2(int step, const Perception&)>;
  explicit ScriptedVelocity(Script s) : script_(std::move(s)) {}
  Decision decide(const Perception& p, ClockMemory& memory) const {
    const int step = static_cast<int>(memory.time);
    memory.time += 1.0;
    Decision d;
    d.force = (script_(step, p) - p.velocity) / p.dt;
    return d;
  }
  std::vector<std::string> eventNames() const override { return {"scripted"}; }
  std::vector<TermInfo> terms() const override { return paperTerms(); }

 private:
  Script script_;
};

RobotDef robotAt(double x, double y, const Vec2& v = Vec2(0, 0)) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.velocity = v;
  r.target = Vec2(100, 100);
  r.goal_radius = 0.5;
  return r;
}

}  // namespace

// Two robots (radius 0.25) at x = ∓1.01, from rest, driven at 1 m/s towards their targets on the
// far side of each other: from step 1 on they move 0.03 m per step and pass through each other —
// Box2D kinematic bodies have no contacts and push nobody. The gap after step k is
// |2.02 − 0.06·k| − 0.5: the overlap starts at step 26 (gap −0.04) and ends around step 42; the
// deepest point is at step 34 (|−0.02| − 0.5 = −0.48).
TEST(Monitor, KinematicBodiesPassThroughAndTheEngineCountsOneOnset) {
  World w;
  RobotDef a = robotAt(-1.01, 0), b = robotAt(1.01, 0);
  a.target = Vec2(100, 0);
  b.target = Vec2(-100, 0);
  w.addRobot(a);
  w.addRobot(b);
  w.setController(std::make_shared<ScriptedVelocity>(
      [](int, const Perception& p) { return Vec2(p.target.x() > p.position.x() ? 1.0 : -1.0, 0.0); }));
  w.step(25);
  EXPECT_TRUE(w.collisions().empty());
  w.step(1);
  ASSERT_EQ(w.collisions().size(), 1u);
  w.step(100 - 26);
  ASSERT_EQ(w.collisions().size(), 1u);
  const CollisionEvent& e = w.collisions()[0];
  EXPECT_EQ(e.step, 26);
  EXPECT_FALSE(e.with_obstacle);
  EXPECT_EQ(e.a, 0);
  EXPECT_EQ(e.b, 1);
  EXPECT_EQ(w.outcome().robot_robot_collisions, 1);
  EXPECT_EQ(w.outcome().robot_obstacle_collisions, 0);
  EXPECT_NEAR(w.outcome().min_clearance_robot_robot, -0.48, 1e-9);
  // Nothing pushed them apart: they are where free flight puts them.
  EXPECT_NEAR(w.positions()[0], -1.01 + 3.0, 1e-9);
  EXPECT_NEAR(w.positions()[2], 1.01 - 3.0, 1e-9);
  EXPECT_NEAR(w.positions()[1], 0.0, 1e-12);
}

// Driven into each other twice: 30 steps together at 1 m/s (gap down to 0.22 − 0.5), 30 apart,
// 30 together, 30 apart. The overlap begins 26 steps into each approach: steps 26 and 86.
TEST(Monitor, TwoApproachesGiveTwoOnsets) {
  World w;
  w.addRobot(robotAt(-1.01, 0, Vec2(1, 0)));
  w.addRobot(robotAt(1.01, 0, Vec2(-1, 0)));
  w.setController(std::make_shared<ScriptedVelocity>([](int step, const Perception& p) {
    const double towards = (step / 30) % 2 == 0 ? 1.0 : -1.0;
    return Vec2(p.position.x() < 0 ? towards : -towards, 0.0);
  }));
  w.step(120);
  ASSERT_EQ(w.collisions().size(), 2u);
  EXPECT_EQ(w.collisions()[0].step, 26);
  EXPECT_EQ(w.collisions()[1].step, 86);
  for (const auto& e : w.collisions()) {
    EXPECT_FALSE(e.with_obstacle);
    EXPECT_EQ(e.a, 0);
    EXPECT_EQ(e.b, 1);
  }
  EXPECT_EQ(w.outcome().robot_robot_collisions, 2);
  EXPECT_NEAR(w.positions()[0], -1.01, 1e-9);  // back where it started
}

// A robot (radius 0.25) at x = −1.01 driven at 1 m/s into a box whose face is at x = 0 and back,
// twice: gap 0.76 − 0.03·k, onset at step 26 of each approach. The box is obstacle 1 but piece 2
// (obstacle 0 is a two-piece wall): the event names the obstacle.
TEST(Monitor, RobotObstacleOnsetOncePerApproachNamedByObstacleIndex) {
  World w;
  w.addObstacle(ObstacleDef::wall({Vec2(-10, 20), Vec2(10, 20), Vec2(10, 30)}, 0.2));
  w.addObstacle(ObstacleDef::box(Vec2(0.5, 0), Vec2(1, 2), 0.0));
  ASSERT_EQ(w.obstaclePieces().size(), 3u);
  w.addRobot(robotAt(-1.01, 0, Vec2(1, 0)));
  w.setController(std::make_shared<ScriptedVelocity>([](int step, const Perception&) {
    return Vec2((step / 30) % 2 == 0 ? 1.0 : -1.0, 0.0);
  }));
  w.step(120);
  ASSERT_EQ(w.collisions().size(), 2u);
  EXPECT_EQ(w.collisions()[0].step, 26);
  EXPECT_EQ(w.collisions()[1].step, 86);
  for (const auto& e : w.collisions()) {
    EXPECT_TRUE(e.with_obstacle);
    EXPECT_EQ(e.a, 0);
    EXPECT_EQ(e.b, 1);
  }
  EXPECT_EQ(w.outcome().robot_obstacle_collisions, 2);
  EXPECT_EQ(w.outcome().robot_robot_collisions, 0);
  // Deepest after step 30: gap 0.76 − 0.9 = −0.14.
  EXPECT_NEAR(w.outcome().min_clearance_robot_obstacle, -0.14, 1e-9);
}

// Into the corner of an L-shaped wall, where its two pieces overlap: one obstacle, one onset.
TEST(Monitor, CornerOfTwoPiecesIsOneOnset) {
  World w;
  w.addObstacle(ObstacleDef::wall({Vec2(0, -2), Vec2(0, 0), Vec2(-2, 0)}, 0.2));
  // From (1, 1) along the diagonal at 0.5 m/s per axis for 60 steps: ends at (0.1, 0.1), the
  // outer corner shared by both pieces.
  w.addRobot(robotAt(1, 1, Vec2(-0.5, -0.5)));
  w.setController(std::make_shared<ScriptedVelocity>([](int, const Perception& p) { return p.velocity; }));
  w.step(60);
  EXPECT_NEAR(w.positions()[0], 0.1, 1e-9);
  ASSERT_EQ(w.collisions().size(), 1u);
  EXPECT_TRUE(w.collisions()[0].with_obstacle);
  EXPECT_EQ(w.collisions()[0].b, 0);
  EXPECT_EQ(w.outcome().robot_obstacle_collisions, 1);
  EXPECT_NEAR(w.outcome().min_clearance_robot_obstacle, -0.25, 1e-9);
}

// A static configuration: clearances by hand.
//   robots: 0 at (0,0) r 0.25; 1 at (1,0) r 0.15; 2 at (−0.8,0) r 0.3
//   gaps: 0–1: 1 − 0.4 = 0.6; 0–2: 0.8 − 0.55 = 0.25; 1–2: 1.8 − 0.45 = 1.35 → min 0.25
//   circle (0,3) r 1: robot 0: 3 − 1.25 = 1.75; robot 1: √10 − 1.15 = 2.012; robot 2: √9.64 − 1.3
//   = 1.805 → min 1.75
TEST(Monitor, MinimumClearanceOfAStaticSceneByHand) {
  World w;
  w.addObstacle(ObstacleDef::circle(Vec2(0, 3), 1.0));
  RobotDef a = robotAt(0, 0), b = robotAt(1, 0), c = robotAt(-0.8, 0);
  b.radius = 0.15;
  c.radius = 0.3;
  w.addRobot(a);
  w.addRobot(b);
  w.addRobot(c);
  w.checkStart();
  w.setController(std::make_shared<ScriptedVelocity>([](int, const Perception&) { return Vec2(0, 0); }));
  w.step(3);
  EXPECT_NEAR(w.outcome().min_clearance_robot_robot, 0.25, 1e-12);
  EXPECT_NEAR(w.outcome().min_clearance_robot_obstacle, 1.75, 1e-12);
  EXPECT_TRUE(w.collisions().empty());
}

TEST(Monitor, ClearanceIsUnsetWithNothingInRange) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.step(2);
  EXPECT_EQ(w.outcome().min_clearance_robot_robot, 1e300);
  EXPECT_EQ(w.outcome().min_clearance_robot_obstacle, 1e300);
}

// The collision monitor must not depend on how far a robot sees. A robot of radius 0.5 with a
// 5 cm vision radius driven 0.29 m into a box overlaps it (gap −0.21): one onset (regression: the
// monitor used to gather obstacles within the vision radius only and counted nothing).
TEST(Monitor, CollisionDetectedWhateverTheVisionRadius) {
  for (double vision : {4.0, 0.05}) {
    World w;
    w.addObstacle(ObstacleDef::box(Vec2(1.5, 0), Vec2(1, 4), 0.0));
    RobotDef r = robotAt(-1, 0);
    r.radius = 0.5;
    r.vision_radius = vision;
    w.addRobot(r);
    w.setController(std::make_shared<ScriptedVelocity>(
        [](int, const Perception& p) { return p.position.x() < 0.7 ? Vec2(1, 0) : Vec2(0, 0); }));
    w.step(100);
    SCOPED_TRACE(vision);
    EXPECT_EQ(w.outcome().robot_obstacle_collisions, 1);
    EXPECT_NEAR(w.outcome().min_clearance_robot_obstacle, 1.0 - 0.71 - 0.5, 1e-9);
  }
}
