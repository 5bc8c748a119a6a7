// The engine's input errors are structured: which item (what, index), which setting (field) and
// why (reason), beside the one-line message, so that the scenario loader names the key path.
#include <gtest/gtest.h>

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
  w.addRobot(robotAt(0.3));
  const EngineError e = caught([&] { w.checkStart(); });
  EXPECT_EQ(e.item(), "robot");
  EXPECT_EQ(e.index(), 0);
  EXPECT_EQ(e.field(), "position");
  EXPECT_NE(std::string(e.what()).find("robot 0 at (0, 0) overlaps robot 1"), std::string::npos) << e.what();
}
