// The engine's input errors are structured: which item (what, index), which setting (field) and
// why (reason), beside the one-line message, so that the scenario loader names the key path.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "engine/world.hpp"

using namespace swarmnav;

namespace {

EngineError caught(const std::function<void()>& f) {
  try {
    f();
  } catch (const EngineError& e) {
    return e;
  }
  ADD_FAILURE() << "no EngineError";
  return EngineError("", 0, "", "", "");
}

RobotDef robotAt(double x) {
  RobotDef r;
  r.position = Vec2(x, 0);
  r.target = Vec2(50, 0);
  return r;
}

}  // namespace

TEST(EngineError, WorldSettingsNameTheirField) {
  WorldDef def;
  def.dt = -1;
  const EngineError e = caught([&] { World w(def); });
  EXPECT_EQ(e.item(), "world");
  EXPECT_EQ(e.index(), -1);
  EXPECT_EQ(e.field(), "dt");
  EXPECT_EQ(std::string(e.what()), "world.dt: " + e.reason());
}

TEST(EngineError, RobotValuesNameTheRobotAndTheField) {
  World w;
  w.addRobot(robotAt(0));
  RobotDef r = robotAt(5);
  r.radius = 0.001;
  EngineError e = caught([&] { w.addRobot(r); });
  EXPECT_EQ(e.item(), "robot");
  EXPECT_EQ(e.index(), 1);
  EXPECT_EQ(e.field(), "radius");
  EXPECT_EQ(std::string(e.what()), "robot 1: " + e.reason());
  r = robotAt(5);
  r.sensing.ray_dropout = 2.0;
  e = caught([&] { w.addRobot(r); });
  EXPECT_EQ(e.field(), "sensing.ray_dropout");
  r = robotAt(5);
  r.max_speed = 100;  // 3 m per step of 0.03 s: more than the radius
  e = caught([&] { w.addRobot(r); });
  EXPECT_EQ(e.field(), "dt");
}

TEST(EngineError, ObstaclesNameTheirIndexAndField) {
  World w;
  w.addObstacle(ObstacleDef::circle(Vec2(10, 0), 1.0));
  EngineError e = caught([&] { w.addObstacle(ObstacleDef::circle(Vec2(20, 0), -1.0)); });
  EXPECT_EQ(e.item(), "obstacle");
  EXPECT_EQ(e.index(), 1);
  EXPECT_EQ(e.field(), "radius");
  // A box valid in double precision, degenerate once Box2D rounds it to float32 far out: the whole
  // shape is at fault, and the message says how far apart float32 coordinates are there.
  e = caught([&] { w.addObstacle(ObstacleDef::box(Vec2(9.99e5, 9.99e5), Vec2(0.02, 0.02), 0.0)); });
  EXPECT_EQ(e.index(), 1);
  EXPECT_EQ(e.field(), "");
  EXPECT_NE(e.reason().find("float32, whose coordinates are 0.0625 m apart"), std::string::npos) << e.reason();
}

TEST(EngineError, StartOverlapsNameTheRobot) {
  World w;
  w.addRobot(robotAt(0));
  w.addRobot(robotAt(0.3));  // 0.3 m apart, radii 0.25 + 0.25
  const EngineError e = caught([&] { w.checkStart(); });
  EXPECT_EQ(e.item(), "robot");
  EXPECT_EQ(e.index(), 1);  // the later robot is at fault: it was placed onto robot 0
  EXPECT_EQ(e.field(), "position");
  EXPECT_EQ(e.otherItem(), "robot");
  EXPECT_EQ(e.otherIndex(), 0);
  EXPECT_NE(std::string(e.what()).find("robot 1 at (0.3, 0) overlaps robot 0 at (0, 0)"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("centres 0.3 m apart, radii sum 0.5 m"), std::string::npos) << e.reason();
}

TEST(EngineError, StartOverlapsBlameTheFirstRobotAtFault) {
  // Robots 0 and 1 are apart (0.6 m > 0.5 m); robot 2 overlaps both (0.2 and 0.4 m away): it is
  // at fault, and the earliest of the robots it overlaps is named.
  World w;
  w.addRobot(robotAt(0));
  w.addRobot(robotAt(0.6));
  w.addRobot(robotAt(0.2));
  EngineError e = caught([&] { w.checkStart(); });
  EXPECT_EQ(e.index(), 2);
  EXPECT_EQ(e.otherItem(), "robot");
  EXPECT_EQ(e.otherIndex(), 0);
  // A robot's obstacles count before the robots it overlaps; of two obstacles, the first.
  World v;
  v.addObstacle(ObstacleDef::circle(Vec2(10, 0), 1.0));
  v.addObstacle(ObstacleDef::circle(Vec2(0.3, 0), 0.1));
  v.addObstacle(ObstacleDef::circle(Vec2(0.2, 0), 0.1));
  v.addRobot(robotAt(0));
  v.addRobot(robotAt(0.3));
  e = caught([&] { v.checkStart(); });
  EXPECT_EQ(e.index(), 0);  // robot 0 (radius 0.25 m) reaches both small circles (surfaces 0.2 and 0.1 m away)
  EXPECT_EQ(e.otherItem(), "obstacle");
  EXPECT_EQ(e.otherIndex(), 1);
  EXPECT_NE(std::string(e.what()).find("overlaps obstacles[1] at the start"), std::string::npos) << e.what();
}

TEST(EngineError, BoxFactoryNamesTheField) {
  EngineError e = caught([] { ObstacleDef::box(Vec2(0, 0), Vec2(0.001, 1), 0.0, "obstacles[2] (box)"); });
  EXPECT_EQ(e.item(), "obstacle");
  EXPECT_EQ(e.field(), "size");
  EXPECT_EQ(std::string(e.what()), "obstacles[2] (box): " + e.reason());
  EXPECT_NE(e.reason().find("at least"), std::string::npos) << e.reason();
  e = caught([] { ObstacleDef::box(Vec2(0, std::nan("")), Vec2(1, 1), 0.0); });
  EXPECT_EQ(e.field(), "center");
  e = caught([] { ObstacleDef::box(Vec2(0, 0), Vec2(1, 1), INFINITY); });
  EXPECT_EQ(e.field(), "angle");
}

TEST(EngineError, RecordingFrameBytesFollowTheLayout) {
  // By hand: float64 position + velocity 32 B; + 8 B heading; introspection with T terms:
  // 1 B event + 4T B weights + 8T B terms + 8 B force; 8 B of time per frame.
  EXPECT_EQ(recordingFrameBytes(false, true, false, false, 4).per_robot, 32u);
  EXPECT_EQ(recordingFrameBytes(false, true, true, false, 4).per_robot, 40u);
  EXPECT_EQ(recordingFrameBytes(false, true, false, true, 4).per_robot, 32u + 1 + 16 + 32 + 8);
  EXPECT_EQ(recordingFrameBytes(false, true, false, true, 0).per_robot, 32u + 1 + 8);
  EXPECT_EQ(recordingFrameBytes(true, false, false, false, 4).per_robot, 8u);
  EXPECT_EQ(recordingFrameBytes(false, true, false, false, 4).per_frame, 8u);
}
