// Thread determinism of the fast step (SPEC section 2): bit-for-bit the same trajectory, outcome
// and robot memories at 1, 2 and 4 threads, on a 1,000-robot crowd among random boxes (the
// swarm_bench scene, smaller) and on a paper-wall-like scene; the same whether the steps come
// in one call or in slices; float32 recording equal to the rounded float64 one. (The spatial
// indices against Box2D: tests/cpp/spatial.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/world.hpp"
#include "support/rng.hpp"
#include "swarmnav/control/paper_controller.hpp"

using namespace swarmnav;

namespace {

using swarmnav::test_support::Rng;

struct Scene {
  std::vector<ObstacleDef> obstacles;
  std::vector<RobotDef> robots;
};

/// The swarm_bench standard scene in small: 2×2 m boxes at 1 per 100 m² over the crowd's area and
/// 20 m ahead, then 1,000 robots on a jittered 2.5 m grid, skipping sites within 0.5 m of a box.
Scene crowdScene() {
  Scene s;
  Rng rng{42};
  const int n = 1000, cols = 32;
  const double spacing = 2.5, width = (cols - 1) * spacing, height = 40 * spacing;
  std::vector<Vec2> centres, axes;
  const double x0 = -4, x1 = width + 20, y0 = -4, y1 = height + 4;
  const int boxes = static_cast<int>(std::lround((x1 - x0) * (y1 - y0) / 100.0));
  for (int b = 0; b < boxes; ++b) {
    const Vec2 c(rng.uniform(x0, x1), rng.uniform(y0, y1));
    const double angle = rng.uniform(0.0, M_PI / 2);
    s.obstacles.push_back(ObstacleDef::box(c, Vec2(2, 2), angle));
    centres.push_back(c);
    axes.emplace_back(std::cos(angle), std::sin(angle));
  }
  for (int site = 0; static_cast<int>(s.robots.size()) < n; ++site) {
    const Vec2 q((site % cols) * spacing + rng.uniform(-0.3, 0.3), (site / cols) * spacing + rng.uniform(-0.3, 0.3));
    bool clear = true;
    for (std::size_t b = 0; b < centres.size() && clear; ++b) {
      const Vec2 d = q - centres[b];
      const double lx = std::abs(d.dot(axes[b])) - 1, ly = std::abs(cross(axes[b], d)) - 1;
      const double out = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
      clear = (out > 0 ? out : std::max(lx, ly)) >= 0.75;
    }
    if (!clear) continue;
    RobotDef r;
    r.position = q;
    r.target = Vec2(width + 1000, height / 2);
    s.robots.push_back(r);
  }
  return s;
}

/// Paper-wall-like: 9 robots (3×3, spacing 2, centred on the origin), a 0.5 × 12 wall at x = 15,
/// cylinders of radius 1.5 at (24, ±4), target (35, 0).
Scene paperScene() {
  Scene s;
  s.obstacles.push_back(ObstacleDef::box(Vec2(15, 0), Vec2(0.5, 12), 0.0));
  s.obstacles.push_back(ObstacleDef::circle(Vec2(24, 4), 1.5));
  s.obstacles.push_back(ObstacleDef::circle(Vec2(24, -4), 1.5));
  for (int k = 0; k < 9; ++k) {
    RobotDef r;
    r.position = Vec2(-2.0 + 2.0 * (k % 3), -2.0 + 2.0 * (k / 3));
    r.target = Vec2(35, 0);
    s.robots.push_back(r);
  }
  return s;
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) h = (h ^ p[k]) * 0x100000001B3ull;
  return h;
}

/// Everything a run produced, as hashes (and the counts, for readable failures).
struct Fingerprint {
  std::uint64_t frames = 0, introspection = 0, outcome = 0, memories = 0;
  std::int64_t frame_count = 0;
  int collisions = 0, arrived = 0, threads = 0;
  bool operator==(const Fingerprint& o) const {
    return frames == o.frames && introspection == o.introspection && outcome == o.outcome &&
           memories == o.memories && frame_count == o.frame_count;
  }
};

Fingerprint fingerprint(const World& w) {
  Fingerprint f;
  std::uint64_t h = 0xcbf29ce484222325ull;
  h = fnv(h, w.framePositions().data(), w.framePositions().size() * sizeof(double));
  h = fnv(h, w.frameVelocities().data(), w.frameVelocities().size() * sizeof(double));
  h = fnv(h, w.framePositionsF32().data(), w.framePositionsF32().size() * sizeof(float));
  h = fnv(h, w.frameTimes().data(), w.frameTimes().size() * sizeof(double));
  h = fnv(h, w.positions(), 2 * sizeof(double) * w.robotCount());
  h = fnv(h, w.velocities(), 2 * sizeof(double) * w.robotCount());
  f.frames = h;
  h = 0xcbf29ce484222325ull;
  h = fnv(h, w.frameEvents().data(), w.frameEvents().size());
  for (const auto* v : {&w.frameWeights(), &w.frameTerms(), &w.frameForces()})
    h = fnv(h, v->data(), v->size() * sizeof(float));
  f.introspection = h;
  h = 0xcbf29ce484222325ull;
  const Outcome& o = w.outcome();
  for (double v : {o.min_clearance_robot_robot, o.min_clearance_robot_obstacle}) h = fnv(h, &v, sizeof v);
  for (std::int64_t v : {o.steps, std::int64_t(o.arrived), std::int64_t(o.robot_robot_collisions),
                         std::int64_t(o.robot_obstacle_collisions)})
    h = fnv(h, &v, sizeof v);
  h = fnv(h, w.arrivalSteps().data(), w.arrivalSteps().size() * sizeof(std::int64_t));
  for (const CollisionEvent& c : w.collisions()) {
    const std::int64_t v[4] = {c.step, c.with_obstacle ? 1 : 0, c.a, c.b};
    h = fnv(h, v, sizeof v);
  }
  f.outcome = h;
  h = 0xcbf29ce484222325ull;
  for (const PaperMemory& m : w.memoriesOf<PaperMemory>()) {
    const double d[8] = {m.since_obstacle, m.average_speed, m.best_goal_distance, m.since_progress,
                         m.trap_goal_distance, m.trapped_time, m.time, double(m.avoid_side)};
    const int b[2] = {m.trapped ? 1 : 0, m.arrived ? 1 : 0};
    h = fnv(h, d, sizeof d);
    h = fnv(h, b, sizeof b);
  }
  f.memories = h;
  f.frame_count = w.frameCount();
  f.collisions = static_cast<int>(w.collisions().size());
  f.arrived = o.arrived;
  f.threads = w.threadCount();
  return f;
}

struct RunOptions {
  int threads = 1;
  int steps = 100;
  int slice = 0;  // > 0: step in calls of this many steps
  bool introspection = false;
  bool float32 = false;
  bool bodies = true;
};

std::unique_ptr<World> makeWorld(const Scene& scene, const RunOptions& o) {
  WorldDef def;
  def.threads = o.threads;
  def.record_every = 1;
  def.introspection = o.introspection;
  def.record_float32 = o.float32;
  def.robot_bodies = o.bodies;
  auto w = std::make_unique<World>(def);
  for (const auto& ob : scene.obstacles) w->addObstacle(ob);
  for (const auto& r : scene.robots) w->addRobot(r);
  w->checkStart();
  w->setController(std::make_shared<PaperController>());
  return w;
}

Fingerprint run(const Scene& scene, const RunOptions& o) {
  auto w = makeWorld(scene, o);
  if (o.slice > 0)
    for (int done = 0; done < o.steps; done += o.slice) w->step(std::min(o.slice, o.steps - done));
  else
    w->step(o.steps);
  return fingerprint(*w);
}

}  // namespace

TEST(ThreadDeterminism, CrowdAmongBoxesAt1_2_4Threads) {
  const Scene scene = crowdScene();
  ASSERT_EQ(scene.robots.size(), 1000u);
  RunOptions o;
  o.steps = 100;
  o.introspection = true;
  const Fingerprint one = run(scene, o);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(one.frame_count, 101);
  for (int threads : {2, 4}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    const Fingerprint other = run(scene, o);
    EXPECT_EQ(other.threads, threads);
    EXPECT_EQ(other.frames, one.frames);
    EXPECT_EQ(other.introspection, one.introspection);
    EXPECT_EQ(other.outcome, one.outcome) << other.collisions << " vs " << one.collisions << " collisions";
    EXPECT_EQ(other.memories, one.memories);
  }
}

TEST(ThreadDeterminism, CrowdSeesObstaclesAndNeighbours) {
  // The crowd scene exercises the sensing paths it is meant to: rays hit, neighbours are seen.
  const Scene scene = crowdScene();
  RunOptions o;
  auto w = makeWorld(scene, o);
  w->step(10);
  EXPECT_GT(w->meanRayHits(), 0.5);
  EXPECT_GT(w->meanNeighbours(), 3.0);
}

TEST(ThreadDeterminism, PaperWallAt1_2_4Threads) {
  const Scene scene = paperScene();
  RunOptions o;
  o.steps = 600;
  o.introspection = true;
  const Fingerprint one = run(scene, o);
  for (int threads : {2, 4}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    EXPECT_TRUE(run(scene, o) == one);
  }
}

TEST(ThreadDeterminism, SlicedStepsMatchOneCall) {
  // The monitor of a step runs fused into the next step's loop, or alone when step() returns:
  // either way the same run.
  const Scene scene = crowdScene();
  RunOptions o;
  o.steps = 40;
  o.threads = 2;
  o.introspection = true;
  const Fingerprint whole = run(scene, o);
  for (int slice : {1, 7}) {
    SCOPED_TRACE(slice);
    o.slice = slice;
    EXPECT_TRUE(run(scene, o) == whole);
  }
}

TEST(ThreadDeterminism, MirrorDoesNotChangeTheRun) {
  // The Box2D robot mirror is a mirror: with or without it, the same trajectory.
  const Scene scene = crowdScene();
  RunOptions o;
  o.steps = 30;
  o.threads = 2;
  const Fingerprint with = run(scene, o);
  o.bodies = false;
  EXPECT_TRUE(run(scene, o) == with);
}

TEST(Mirror, BodiesSitWhereTheRobotsAre) {
  // The Box2D kinematic mirror holds each robot at the float32 of its exact position, every step
  // (several mirror worlds: 1,000 robots).
  const Scene scene = crowdScene();
  RunOptions o;
  o.threads = 2;
  auto w = makeWorld(scene, o);
  for (int k = 0; k < 3; ++k) {
    w->step(k == 0 ? 1 : 17);
    const std::vector<double> mirror = w->mirrorPositions();
    ASSERT_EQ(mirror.size(), 2 * scene.robots.size());
    for (std::size_t c = 0; c < mirror.size(); ++c)
      ASSERT_EQ(mirror[c], static_cast<double>(static_cast<float>(w->positions()[c]))) << c;
  }
  o.bodies = false;
  EXPECT_TRUE(makeWorld(scene, o)->mirrorPositions().empty());
}

TEST(State, PositionAndVelocityBuffersStayPut) {
  // Python holds zero-copy views of positions() and velocities(): stepping (double-buffered
  // inside) must not move them.
  const Scene scene = paperScene();
  RunOptions o;
  o.threads = 2;
  auto w = makeWorld(scene, o);
  const double* p = w->positions();
  const double* v = w->velocities();
  w->step(3);
  w->step(1);
  EXPECT_EQ(w->positions(), p);
  EXPECT_EQ(w->velocities(), v);
  EXPECT_NE(p[0], scene.robots[0].position.x());  // and they show the current state
}

TEST(Recording, Float32FramesAreTheRoundedFloat64Frames) {
  const Scene scene = paperScene();
  RunOptions o;
  o.steps = 50;
  auto a = makeWorld(scene, o);
  o.float32 = true;
  auto b = makeWorld(scene, o);
  a->step(50);
  b->step(50);
  ASSERT_EQ(b->framePositions().size(), 0u);
  ASSERT_EQ(b->frameVelocities().size(), 0u);
  ASSERT_EQ(a->framePositions().size(), b->framePositionsF32().size());
  ASSERT_EQ(a->frameVelocities().size(), b->frameVelocitiesF32().size());
  for (std::size_t k = 0; k < a->framePositions().size(); ++k)
    ASSERT_EQ(static_cast<float>(a->framePositions()[k]), b->framePositionsF32()[k]) << k;
  for (std::size_t k = 0; k < a->frameVelocities().size(); ++k)
    ASSERT_EQ(static_cast<float>(a->frameVelocities()[k]), b->frameVelocitiesF32()[k]) << k;
  EXPECT_EQ(a->frameCount(), b->frameCount());
}

TEST(Recording, RecordingBytesIsWhatTheRecordingGrowsBy) {
  const Scene scene = paperScene();
  for (bool f32 : {false, true})
    for (int every : {1, 3})
      for (bool intro : {false, true}) {
        SCOPED_TRACE(testing::Message() << "float32 " << f32 << " every " << every << " introspection " << intro);
        WorldDef def;
        def.record_every = every;
        def.record_float32 = f32;
        def.introspection = intro;
        World w(def);
        for (const auto& ob : scene.obstacles) w.addObstacle(ob);
        for (const auto& r : scene.robots) w.addRobot(r);
        w.setController(std::make_shared<PaperController>());
        const std::uint64_t first = w.recordingBytes(10);  // frame 0 included: not started yet
        w.step(10);
        EXPECT_EQ(w.recordedBytes(), first);
        const std::uint64_t more = w.recordingBytes(11);
        w.step(11);
        EXPECT_EQ(w.recordedBytes(), first + more);
        EXPECT_EQ(w.recordingBytes(0), 0u);
      }
}
