// The robot models inside the world: with every model on, a run is bit-identical at 1, 2 and 4
// threads and under reversed creation order; latency k shows where a neighbour was k steps ago;
// unicycles never move sideways; rays see robots' bodies; bad values are refused by key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "swarmnav/control/paper_controller.hpp"
#include "engine/world.hpp"

using namespace swarmnav;

namespace {

/// Every model on, at moderate levels; half the robots unicycles.
RobotDef realRobot(double x, double y, const Vec2& target, int identity) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.target = target;
  r.identity = identity;
  r.sensing.ray_noise = 0.02;
  r.sensing.ray_noise_relative = 0.01;
  r.sensing.ray_dropout = 0.05;
  r.sensing.ray_spurious = 0.01;
  r.sensing.neighbour_position_noise = 0.05;
  r.sensing.neighbour_velocity_noise = 0.05;
  r.sensing.neighbour_miss = 0.1;
  r.sensing.latency_steps = 3;
  r.sensing.field_of_view = identity % 3 == 0 ? 270.0 : 360.0;
  r.sensing.self_position_noise = 0.01;
  r.sensing.self_velocity_noise = 0.01;
  r.sensing.odometry_drift = 0.01;
  r.sensing.rays_hit_robots = true;
  r.actuation.velocity_noise = 0.02;
  r.actuation.max_acceleration = 6.0;
  r.actuation.lag = 0.1;
  if (identity % 2 == 0) r.kinematics.kind = Kinematics::Unicycle, r.kinematics.wheel_base = 0.3;
  return r;
}

/// 150 robots (two Box2D shards of the robot mirror) between boxes, crossing towards two targets.
std::vector<RobotDef> crowd() {
  std::vector<RobotDef> defs;
  for (int k = 0; k < 150; ++k) {
    const int row = k / 20, col = k % 20;
    const Vec2 target = k % 2 ? Vec2(60, 10) : Vec2(60, 40);
    defs.push_back(realRobot(1.2 * col, 1.2 * row + 5, target, k));
  }
  return defs;
}

std::unique_ptr<World> build(const std::vector<RobotDef>& defs, int threads, bool reversed) {
  WorldDef d;
  d.threads = threads;
  d.seed = 77;
  auto w = std::make_unique<World>(d);
  w->addObstacle(ObstacleDef::box(Vec2(35, 20), Vec2(3, 12), 0.3));
  w->addObstacle(ObstacleDef::circle(Vec2(45, 35), 2.0));
  const int n = static_cast<int>(defs.size());
  for (int i = 0; i < n; ++i) w->addRobot(defs[reversed ? n - 1 - i : i]);
  w->setController(std::make_shared<PaperController>());
  return w;
}

}  // namespace

TEST(RobotModels, EveryModelOnIsBitIdenticalAt1_2_4ThreadsAndInReverseOrder) {
  const auto defs = crowd();
  const int n = static_cast<int>(defs.size());
  auto one = build(defs, 1, false);
  one->step(100);
  const std::vector<double> frames = one->framePositions();
  const std::vector<double> headings = one->frameHeadings();
  ASSERT_EQ(headings.size(), static_cast<std::size_t>(101 * n));
  for (int threads : {2, 4}) {
    SCOPED_TRACE(threads);
    auto w = build(defs, threads, false);
    w->step(100);
    EXPECT_TRUE(w->framePositions() == frames);
    EXPECT_TRUE(w->frameVelocities() == one->frameVelocities());
    EXPECT_TRUE(w->frameHeadings() == headings);
    EXPECT_EQ(w->outcome().robot_robot_collisions, one->outcome().robot_robot_collisions);
  }
  auto rev = build(defs, 2, true);
  rev->step(100);
  const auto& fr = rev->framePositions();
  const auto& hr = rev->frameHeadings();
  bool same = true;
  for (int f = 0; f <= 100 && same; ++f)
    for (int i = 0; i < n; ++i) {
      const int j = n - 1 - i;
      same = same && fr[(f * n + j) * 2] == frames[(f * n + i) * 2] && fr[(f * n + j) * 2 + 1] == frames[(f * n + i) * 2 + 1] &&
             hr[f * n + j] == headings[f * n + i];
    }
  EXPECT_TRUE(same);
  // Not vacuous: the crowd moved, saw each other through the rays, and the noise changed the run.
  EXPECT_GT(one->meanRayHits(), 0.5);
  double moved = 0;
  for (int i = 0; i < n; ++i) moved = std::max(moved, (Vec2(one->positions()[2 * i], one->positions()[2 * i + 1]) - defs[i].position).norm());
  EXPECT_GT(moved, 2.0);
  std::vector<RobotDef> truthful = defs;
  for (auto& r : truthful) r.sensing = SensingDef{}, r.actuation = ActuationDef{};
  auto t = build(truthful, 1, false);
  t->step(100);
  EXPECT_FALSE(t->framePositions() == frames);
}

// With latency k and nothing else, robot 0 perceives robot 1 exactly where the recording has it
// k steps before (seen from robot 0's position now).
TEST(RobotModels, LatencyShowsTheNeighbourOfStepTMinusK) {
  for (int k : {1, 4, 9}) {
    SCOPED_TRACE(k);
    World w;
    RobotDef a, b;
    a.position = Vec2(0, 0), a.target = Vec2(20, 0), a.sensing.latency_steps = k;
    b.position = Vec2(0, 2), b.target = Vec2(20, 6);
    w.addRobot(a);
    w.addRobot(b);
    w.setController(std::make_shared<PaperController>());
    for (int t = 1; t <= 30; ++t) {
      w.step(1);
      const Perception p = w.perceptionOf(0);  // what step t sensed, from the state of step t − 1
      ASSERT_EQ(p.neighbours.size, 1u);
      const int sensed = t - 1, then = std::max(sensed - k, 0);
      const auto& f = w.framePositions();
      const auto& v = w.frameVelocities();
      const Vec2 q0(f[(sensed * 2) * 2], f[(sensed * 2) * 2 + 1]);
      const Vec2 p0(v[(sensed * 2) * 2], v[(sensed * 2) * 2 + 1]);
      const Vec2 q1(f[(then * 2 + 1) * 2], f[(then * 2 + 1) * 2 + 1]);
      const Vec2 p1(v[(then * 2 + 1) * 2], v[(then * 2 + 1) * 2 + 1]);
      ASSERT_EQ(p.neighbours[0].offset, Vec2(q1 - q0)) << t;
      ASSERT_EQ(p.neighbours[0].relative_velocity, Vec2(p1 - p0)) << t;
      ASSERT_EQ(p.position, q0);  // its own state has no latency
    }
  }
}

// A unicycle's recorded velocity is always along its recorded heading, and it still gets there.
TEST(RobotModels, UnicycleNeverMovesSidewaysAndArrives) {
  World w;
  for (int k = 0; k < 6; ++k) {
    RobotDef r;
    r.position = Vec2(0, 1.0 * k);
    r.velocity = Vec2(0.3, 1.0);  // sideways at the start: projected onto the heading
    r.target = Vec2(15, -5);
    r.kinematics.kind = Kinematics::Unicycle;
    r.kinematics.max_angular_speed = 3.0;
    w.addRobot(r);
  }
  w.addObstacle(ObstacleDef::circle(Vec2(7, -1), 1.0));
  w.setController(std::make_shared<PaperController>());
  w.step(1500);
  const auto& h = w.frameHeadings();
  const auto& v = w.frameVelocities();
  const auto& f = w.framePositions();
  const int n = 6;
  double worst = 0, turn = 0;
  for (std::int64_t fr = 0; fr < w.frameCount(); ++fr)
    for (int i = 0; i < n; ++i) {
      const Vec2 dir(std::cos(h[fr * n + i]), std::sin(h[fr * n + i]));
      const Vec2 vel(v[(fr * n + i) * 2], v[(fr * n + i) * 2 + 1]);
      worst = std::max(worst, std::abs(cross(dir, vel)));
      if (fr > 0) {
        const Vec2 step(f[(fr * n + i) * 2] - f[((fr - 1) * n + i) * 2], f[(fr * n + i) * 2 + 1] - f[((fr - 1) * n + i) * 2 + 1]);
        worst = std::max(worst, std::abs(cross(dir, step)) / w.dt());
        turn = std::max(turn, std::abs(std::remainder(h[fr * n + i] - h[(fr - 1) * n + i], 2 * M_PI)));
      }
    }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LE(turn, 3.0 * w.dt() + 1e-12);
  EXPECT_EQ(w.outcome().arrived, n);
}

// Robot 1 sits 3 m east of robot 0: with rays_hit_robots, robot 0's ray 0 (east) reads its body
// surface at 3 − 0.25 m (Box2D casts in float32); without, nothing.
TEST(RobotModels, RaysSeeTheRobotsBodies) {
  for (bool on : {false, true}) {
    World w;
    RobotDef a, b;
    a.position = Vec2(0, 0), a.target = Vec2(0, 0);
    a.sensing.rays_hit_robots = on;
    b.position = Vec2(3, 0), b.target = Vec2(3, 0);
    w.addRobot(a);
    w.addRobot(b);
    const Perception p = w.perceptionOf(0);
    if (!on) {
      EXPECT_EQ(p.obstacles.size, 0u);
      continue;
    }
    ASSERT_GE(p.obstacles.size, 1u);
    EXPECT_EQ(p.obstacles[0].ray, 0);
    EXPECT_NEAR(p.obstacles[0].distance, 2.75, 1e-5);
    // Rays 1 and 31 (±11.25°) pass the body too: 3·cos θ − √(r² − 9·sin²θ).
    const double th = 2 * M_PI / 32, d = 3 * std::cos(th) - std::sqrt(0.0625 - 9 * std::sin(th) * std::sin(th));
    ASSERT_EQ(p.obstacles.size, 1u + (std::isfinite(d) ? 2u : 0u));
    EXPECT_EQ(p.neighbours.size, 1u);  // and it is still a neighbour
  }
}

TEST(RobotModels, BadValuesAreRefusedByKey) {
  auto refuse = [](auto edit, const std::string& key) {
    World w;
    RobotDef r;
    edit(r);
    try {
      w.addRobot(r);
      ADD_FAILURE() << key << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refuse([](RobotDef& r) { r.sensing.ray_noise = -0.1; }, "sensing.ray_noise");
  refuse([](RobotDef& r) { r.sensing.ray_dropout = 1.5; }, "sensing.ray_dropout");
  refuse([](RobotDef& r) { r.sensing.neighbour_miss = std::nan(""); }, "sensing.neighbour_miss");
  refuse([](RobotDef& r) { r.sensing.latency_steps = -1; }, "sensing.latency_steps");
  refuse([](RobotDef& r) { r.sensing.field_of_view = 0; }, "sensing.field_of_view");
  refuse([](RobotDef& r) { r.actuation.lag = -1; }, "actuation.lag");
  refuse([](RobotDef& r) { r.kinematics.max_angular_speed = 0; }, "max_angular_speed");
}
