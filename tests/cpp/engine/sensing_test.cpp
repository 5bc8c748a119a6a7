// Sensing (SPEC section 3): range rays against obstacles only, neighbours within the vision
// radius with line of sight, and the perception record as the only thing a controller gets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/paper_terms.hpp"

using namespace swarmnav;

namespace {

constexpr double kRayTol = 1e-5;  // Box2D casts rays in float32

RobotDef robotAt(double x, double y) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.target = Vec2(30, 0);
  return r;
}

/// A controller that does nothing but remember the perceptions it received (thread-safe).
class Recorder final : public ControllerWithMemory<Recorder, ClockMemory> {
 public:
  struct Seen {
    Vec2 position, velocity, target;
    double goal_radius, radius, max_speed, vision_radius, dt;
    int rays;
    std::vector<NeighbourReading> neighbours;
    std::vector<ObstacleReading> obstacles;
  };
  Decision decide(const Perception& p, ClockMemory&) const {
    Seen s{p.position, p.velocity, p.target, p.goal_radius, p.radius, p.max_speed, p.vision_radius, p.dt,
           p.rays, {p.neighbours.begin(), p.neighbours.end()}, {p.obstacles.begin(), p.obstacles.end()}};
    std::lock_guard<std::mutex> lock(mutex_);
    seen_.push_back(std::move(s));
    return Decision{};
  }
  std::vector<std::string> eventNames() const override { return {"record"}; }
  std::vector<TermInfo> terms() const override { return paperTerms(); }
  std::vector<Seen> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::move(seen_);
  }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<Seen> seen_;
};

bool hasNeighbourAt(const Perception& p, const Vec2& offset) {
  for (const auto& n : p.neighbours)
    if ((n.offset - offset).norm() < 1e-12) return true;
  return false;
}

}  // namespace

// Robot at the origin, box centred at x = 3, 0.5 wide and 2 tall: its face is at x = 2.75.
// Ray 0 (along +x) hits at 2.75 m; rays ±1 (±11.25°) cross x = 2.75 at y = ±0.547 (< 1): they hit
// at 2.75/cos(11.25°) = 2.8039 m; rays ±2 (±22.5°) pass at y = ±1.139 and ±1.346: they miss.
TEST(Sensing, RayHitsAWallAtTheHandDistance) {
  World w;
  w.addObstacle(ObstacleDef::box(Vec2(3, 0), Vec2(0.5, 2), 0.0));
  w.addRobot(robotAt(0, 0));
  const Perception p = w.perceptionOf(0);
  ASSERT_EQ(p.obstacles.size, 3u);
  // In ray order: 0, 1, 31.
  EXPECT_EQ(p.obstacles[0].ray, 0);
  EXPECT_EQ(p.obstacles[1].ray, 1);
  EXPECT_EQ(p.obstacles[2].ray, 31);
  const double slant = 2.75 / std::cos(2 * M_PI / 32);
  EXPECT_NEAR(p.obstacles[0].distance, 2.75, kRayTol);
  EXPECT_NEAR(p.obstacles[0].offset.x(), 2.75, kRayTol);
  EXPECT_NEAR(p.obstacles[0].offset.y(), 0.0, kRayTol);
  EXPECT_NEAR(p.obstacles[1].distance, slant, kRayTol);
  EXPECT_NEAR(p.obstacles[1].offset.x(), 2.75, kRayTol);
  EXPECT_NEAR(p.obstacles[1].offset.y(), 2.75 * std::tan(2 * M_PI / 32), kRayTol);
  EXPECT_NEAR(p.obstacles[2].distance, slant, kRayTol);
  EXPECT_NEAR(p.obstacles[2].offset.y(), -2.75 * std::tan(2 * M_PI / 32), kRayTol);
  for (const auto& r : p.obstacles) EXPECT_NEAR(r.offset.norm(), r.distance, 1e-9);
}

// Ray k points at angle 2πk/rays. Inside a square room with inner faces at ±1.9 (wall through
// ±2, 0.2 thick), 8 rays: the axis rays hit at 1.9 m, the diagonal ones at the inner corners,
// 1.9·√2 = 2.687 m.
TEST(Sensing, RayDirectionsFollowTheRingConvention) {
  World w;
  w.addObstacle(ObstacleDef::wall({Vec2(-2, -2), Vec2(2, -2), Vec2(2, 2), Vec2(-2, 2), Vec2(-2, -2)}, 0.2));
  RobotDef r = robotAt(0, 0);
  r.rays = 8;
  w.addRobot(r);
  const Perception p = w.perceptionOf(0);
  ASSERT_EQ(p.rays, 8);
  ASSERT_EQ(p.obstacles.size, 8u);
  for (int k = 0; k < 8; ++k) {
    const auto& hit = p.obstacles[k];
    EXPECT_EQ(hit.ray, k);
    const double expected = (k % 2 == 0) ? 1.9 : 1.9 * std::sqrt(2.0);
    EXPECT_NEAR(hit.distance, expected, kRayTol) << "ray " << k;
    const double a = 2 * M_PI * k / 8;
    EXPECT_NEAR(hit.offset.x(), expected * std::cos(a), kRayTol) << "ray " << k;
    EXPECT_NEAR(hit.offset.y(), expected * std::sin(a), kRayTol) << "ray " << k;
  }
}

// Rays do not hit robots: another robot right in front (at 1.5 m) does not shadow the wall.
TEST(Sensing, RaysPassThroughRobots) {
  World w;
  w.addObstacle(ObstacleDef::box(Vec2(3, 0), Vec2(0.5, 2), 0.0));
  w.addRobot(robotAt(0, 0));
  w.addRobot(robotAt(1.5, 0));
  const Perception p = w.perceptionOf(0);
  ASSERT_EQ(p.obstacles.size, 3u);
  EXPECT_EQ(p.obstacles[0].ray, 0);
  EXPECT_NEAR(p.obstacles[0].distance, 2.75, kRayTol);
  // The robot in front is a neighbour, not an obstacle.
  ASSERT_EQ(p.neighbours.size, 1u);
  EXPECT_NEAR(p.neighbours[0].distance, 1.5, 1e-12);
}

TEST(Sensing, RobotsAloneGiveNoObstacleReadings) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.addRobot(robotAt(1.5, 0));
  w.addRobot(robotAt(0, 1.5));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(w.perceptionOf(i).obstacles.size, 0u) << "robot " << i;
}

// Out of range of every obstacle: no readings. The box at (3.5, 3.5), 0.5 × 0.5, lies inside the
// ±4 m square around the robot, but its nearest corner (3.25, 3.25) is 4.596 m away: beyond the
// 4 m rays. The box at (10, 0) is far off.
TEST(Sensing, NoReadingsBeyondTheRayLength) {
  World w;
  w.addObstacle(ObstacleDef::box(Vec2(3.5, 3.5), Vec2(0.5, 0.5), 0.0));
  w.addObstacle(ObstacleDef::box(Vec2(10, 0), Vec2(0.5, 0.5), 0.0));
  w.addRobot(robotAt(0, 0));
  EXPECT_EQ(w.perceptionOf(0).obstacles.size, 0u);
  w.step(1);  // and during a step (the robot moved only a few cm)
  EXPECT_EQ(w.meanRayHits(), 0.0);
}

// A neighbour behind a wall is not seen, one in the open is, one beyond the vision radius is not.
TEST(Sensing, LineOfSightAndVisionRadius) {
  for (bool los : {true, false}) {
    WorldDef def;
    def.line_of_sight = los;
    World w(def);
    w.addObstacle(ObstacleDef::box(Vec2(1.5, 0), Vec2(0.2, 2), 0.0));
    w.addRobot(robotAt(0, 0));     // 0: the observer
    w.addRobot(robotAt(3, 0));     // 1: behind the wall, 3 m
    w.addRobot(robotAt(0, 3));     // 2: in the open, 3 m
    w.addRobot(robotAt(-4.5, 0));  // 3: in the open, 4.5 m: beyond the 4 m vision radius
    const Perception p = w.perceptionOf(0);
    SCOPED_TRACE(los ? "line_of_sight on" : "line_of_sight off");
    EXPECT_TRUE(hasNeighbourAt(p, Vec2(0, 3)));
    EXPECT_EQ(hasNeighbourAt(p, Vec2(3, 0)), !los);
    EXPECT_FALSE(hasNeighbourAt(p, Vec2(-4.5, 0)));
    EXPECT_EQ(p.neighbours.size, los ? 1u : 2u);
    // Symmetric: robot 1 sees robot 0 only without line of sight.
    EXPECT_EQ(hasNeighbourAt(w.perceptionOf(1), Vec2(-3, 0)), !los);
    // sightPairs agrees: (0,2) always, (0,1) only without line of sight, never (0,3).
    const auto pairs = w.sightPairs(w.positions());
    auto has = [&](int a, int b) { return std::find(pairs.begin(), pairs.end(), std::make_pair(a, b)) != pairs.end(); };
    EXPECT_TRUE(has(0, 2));
    EXPECT_EQ(has(0, 1), !los);
    EXPECT_FALSE(has(0, 3));
  }
}

// A controller gets its own robot's local view only: for every robot and step, the neighbours are
// exactly the robots within its vision radius, as offsets q_j − q_i and p_j − p_i of the state
// at the start of the step, and its own fields are its own.
TEST(Sensing, ControllersReceiveOnlyTheirLocalView) {
  World w;
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(3, 0), Vec2(0, -2.5), Vec2(5.5, 0.5), Vec2(-10, -10)};
  const std::vector<Vec2> vel = {Vec2(0.1, 0), Vec2(-0.2, 0.1), Vec2(0, 0.3), Vec2(0.05, -0.05), Vec2(0.2, 0.2)};
  for (std::size_t i = 0; i < start.size(); ++i) {
    RobotDef r = robotAt(start[i].x(), start[i].y());
    r.velocity = vel[i];
    r.radius = 0.2 + 0.01 * i;
    r.target = Vec2(20.0 + i, -5.0);
    r.goal_radius = 1.5 + 0.1 * i;
    w.addRobot(r);
  }
  auto rec = std::make_shared<Recorder>();
  w.setController(rec);
  const int n = w.robotCount();
  for (int step = 0; step < 5; ++step) {
    const std::vector<double> q(w.positions(), w.positions() + 2 * n);
    const std::vector<double> p(w.velocities(), w.velocities() + 2 * n);
    w.step(1);
    auto seen = rec->take();
    ASSERT_EQ(seen.size(), static_cast<std::size_t>(n));
    std::vector<int> matched(n, 0);
    for (const auto& s : seen) {
      int i = -1;
      for (int k = 0; k < n; ++k)
        if (s.position == Vec2(q[2 * k], q[2 * k + 1])) i = k;
      ASSERT_GE(i, 0) << "a perception whose position is no robot's position at the start of the step";
      ++matched[i];
      const RobotDef& def = w.robot(i);
      EXPECT_EQ(s.velocity, Vec2(p[2 * i], p[2 * i + 1]));
      EXPECT_EQ(s.target, def.target);
      EXPECT_EQ(s.goal_radius, def.goal_radius);
      EXPECT_EQ(s.radius, def.radius);
      EXPECT_EQ(s.max_speed, def.max_speed);
      EXPECT_EQ(s.vision_radius, def.vision_radius);
      EXPECT_EQ(s.rays, def.rays);
      EXPECT_EQ(s.dt, w.dt());
      EXPECT_TRUE(s.obstacles.empty());
      // Expected neighbours, by hand from the snapshot.
      std::vector<NeighbourReading> expected;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec2 d(q[2 * j] - q[2 * i], q[2 * j + 1] - q[2 * i + 1]);
        if (d.norm() <= def.vision_radius)
          expected.push_back({d, Vec2(p[2 * j] - p[2 * i], p[2 * j + 1] - p[2 * i + 1]), d.norm()});
      }
      ASSERT_EQ(s.neighbours.size(), expected.size()) << "robot " << i << " step " << step;
      for (const auto& e : expected) {
        bool found = false;
        for (const auto& got : s.neighbours)
          if ((got.offset - e.offset).norm() < 1e-12) {
            found = true;
            EXPECT_NEAR((got.relative_velocity - e.relative_velocity).norm(), 0.0, 1e-12);
            EXPECT_NEAR(got.distance, e.distance, 1e-12);
          }
        EXPECT_TRUE(found) << "robot " << i << " misses neighbour at " << e.offset.transpose();
      }
    }
    for (int i = 0; i < n; ++i) EXPECT_EQ(matched[i], 1) << "robot " << i;
  }
  // The scene is what the test says: robot 0 sees 1 and 2, robot 4 sees nobody, robot 3 sees 1.
  const Perception p0 = w.perceptionOf(0);
  EXPECT_EQ(p0.neighbours.size, 2u);
  EXPECT_EQ(w.perceptionOf(4).neighbours.size, 0u);
  EXPECT_EQ(w.perceptionOf(3).neighbours.size, 1u);
}

// Neighbours arrive in a canonical order (by offset), independent of robot indices.
TEST(Sensing, NeighboursAreInCanonicalOrder) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.addRobot(robotAt(1, 1));
  w.addRobot(robotAt(-1, 2));
  w.addRobot(robotAt(1, -1));
  w.addRobot(robotAt(-2, 0));
  const Perception p = w.perceptionOf(0);
  ASSERT_EQ(p.neighbours.size, 4u);
  for (std::size_t k = 1; k < p.neighbours.size; ++k) {
    const Vec2& a = p.neighbours[k - 1].offset;
    const Vec2& b = p.neighbours[k].offset;
    EXPECT_TRUE(a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()));
  }
}

// world.hpp documents perceptionOf(i) as "the perception record robot i received in the last
// step" (regression: it used to re-sense the state after the step).
TEST(Sensing, PerceptionOfReturnsWhatTheRobotReceivedInTheLastStep) {
  World w;
  RobotDef a = robotAt(0, 0);
  a.velocity = Vec2(1, 0);
  w.addRobot(a);
  w.addRobot(robotAt(2, 0));
  auto rec = std::make_shared<Recorder>();
  w.setController(rec);
  w.step(1);
  const auto seen = rec->take();
  const Perception p = w.perceptionOf(0);
  // Robot 0 started at the origin and has moved since: the record must be the one of the step.
  EXPECT_EQ(p.position, Vec2(0, 0));
  EXPECT_EQ(p.velocity, Vec2(1, 0));
  bool matched = false;
  for (const auto& s : seen) {
    if (s.position != p.position) continue;
    matched = true;
    ASSERT_EQ(s.neighbours.size(), p.neighbours.size);
    for (std::size_t k = 0; k < s.neighbours.size(); ++k) EXPECT_EQ(s.neighbours[k].offset, p.neighbours[k].offset);
  }
  EXPECT_TRUE(matched);
  EXPECT_NE(w.positions()[0], 0.0);
}
