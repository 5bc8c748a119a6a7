// Thread determinism of the fast step (SPEC section 2): bit-for-bit the same trajectory, outcome
// and robot memories at 1, 2 and 4 threads, on a 1,000-robot crowd among random boxes (the
// swarm_bench scene, smaller) and on a paper-wall-like scene; the same whether the steps come
// in one call or in slices; float32 recording equal to the rounded float64 one; and the obstacle
// index that replaces Box2D's tree queries giving exactly Box2D's answers.
#include <gtest/gtest.h>

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "neighbour_grid.hpp"
#include "obstacle_world.hpp"
#include "swarmnav/obstacle.hpp"
#include "swarmnav/paper_controller.hpp"
#include "swarmnav/world.hpp"

using namespace swarmnav;

namespace {

/// splitmix64, so that the scene does not depend on the C++ library's distributions.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53); }
};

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
  for (const RobotMemory& m : w.memories()) {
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

TEST(NeighbourGrid, DenseAndHashedLayoutsVisitTheSameRobotsInTheSameOrder) {
  Rng rng{11};
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    const int n = 50 + 400 * trial;
    const double spread = trial % 2 ? 30.0 : 200.0;
    std::vector<double> pos(2 * n), vel(2 * n), rad(n);
    for (int i = 0; i < n; ++i) {
      pos[2 * i] = rng.uniform(-spread, spread) + (trial == 5 && i % 2 ? 5e4 : 0.0);  // 5: two far groups
      pos[2 * i + 1] = rng.uniform(-spread, spread);
      vel[2 * i] = rng.uniform(-2, 2), vel[2 * i + 1] = rng.uniform(-2, 2);
      rad[i] = rng.uniform(0.1, 0.5);
    }
    NeighbourGrid dense, hashed;
    dense.build(pos.data(), n, 4.0, vel.data(), rad.data());
    hashed.build(pos.data(), n, 4.0, vel.data(), rad.data(), false);
    EXPECT_EQ(dense.dense(), trial != 5 && spread < 100) << "layout chosen";
    EXPECT_FALSE(hashed.dense());
    for (int q = 0; q < 500; ++q) {
      const Vec2 p = q < n ? Vec2(pos[2 * q], pos[2 * q + 1]) : Vec2(rng.uniform(-spread - 8, spread + 8), rng.uniform(-spread - 8, spread + 8));
      const double reach = rng.uniform(0.0, 5.0);
      for (int mode = 0; mode < 2; ++mode) {
        std::vector<int> a, b;
        auto collect = [](std::vector<int>& out) {
          return [&out](const NeighbourGrid::Slot& s) { out.push_back(s.index); };
        };
        if (mode == 0) {
          dense.forEachNearSlot(p, collect(a));
          hashed.forEachNearSlot(p, collect(b));
        } else {
          dense.forEachNearSlotWithin(p, reach, collect(a));
          hashed.forEachNearSlotWithin(p, reach, collect(b));
          // Every robot within reach is visited.
          for (int j = 0; j < n; ++j) {
            const bool in3x3 = std::abs(std::floor(pos[2 * j] / 4.0) - std::floor(p.x() / 4.0)) <= 1 &&
                               std::abs(std::floor(pos[2 * j + 1] / 4.0) - std::floor(p.y() / 4.0)) <= 1;
            if (in3x3 && std::hypot(pos[2 * j] - p.x(), pos[2 * j + 1] - p.y()) <= reach) {
              EXPECT_NE(std::find(a.begin(), a.end(), j), a.end()) << "robot " << j << " within reach";
            }
          }
        }
        ASSERT_EQ(a, b) << "query " << q << " mode " << mode;
      }
    }
  }
}

TEST(ObstacleIndex, FastAtan2IsWithin2e6Radians) {
  // castRing picks candidate rays by this angle, widened by 1e-4 rad and a ray: the error must stay far below.
  Rng rng{3};
  double worst = 0;
  for (int k = 0; k < 200000; ++k) {
    double x = rng.uniform(-1, 1), y = rng.uniform(-1, 1);
    if (k % 7 == 0) x *= 1e-7;
    if (k % 11 == 0) y *= 1e-7;
    double e = std::abs(ObstacleWorld::fastAtan2(y, x) - std::atan2(y, x));
    worst = std::max(worst, std::min(e, 2 * M_PI - e));
  }
  for (int k = 0; k <= 100000; ++k) {
    const double a = k / 1e5;
    worst = std::max(worst, std::abs(ObstacleWorld::fastAtan2(a, 1.0) - std::atan(a)));
  }
  EXPECT_LT(worst, 2e-6);
}

namespace {

struct Collect : b2QueryCallback {
  std::vector<int>* out;
  bool ReportFixture(b2Fixture* f) override {
    out->push_back(static_cast<int>(f->GetUserData().pointer));
    return true;
  }
};

}  // namespace

TEST(ObstacleIndex, AnswersExactlyWhatBox2DAnswers) {
  // gather == b2World::QueryAABB; the ring of rays and the line-of-sight test == casting against
  // every gathered piece with Box2D; near the origin and 900 km away (float32 rounding).
  Rng rng{7};
  for (double offset : {0.0, 9e5}) {
    SCOPED_TRACE(offset);
    ObstacleWorld index;
    b2World ref(b2Vec2(0, 0));
    b2BodyDef bd;
    b2Body* body = ref.CreateBody(&bd);
    std::vector<b2Fixture*> fixtures;
    for (int k = 0; k < 150; ++k) {
      ObstaclePiece p;
      const Vec2 c(offset + rng.uniform(-30, 30), 0.5 * offset + rng.uniform(-30, 30));
      b2FixtureDef fd;
      fd.userData.pointer = static_cast<uintptr_t>(k);
      b2CircleShape circle;
      b2PolygonShape polygon;
      if (k % 3 == 0) {
        p.is_circle = true;
        p.center = c;
        p.radius = rng.uniform(0.2, 2.0);
        circle.m_p.Set(static_cast<float>(c.x()), static_cast<float>(c.y()));
        circle.m_radius = static_cast<float>(p.radius);
        fd.shape = &circle;
      } else {
        const double a = rng.uniform(0, M_PI), w = rng.uniform(0.1, 3), h = rng.uniform(0.1, 3);
        const Vec2 ax(std::cos(a), std::sin(a)), ay(-ax.y(), ax.x());
        p.points = {c - ax * w - ay * h, c + ax * w - ay * h, c + ax * w + ay * h, c - ax * w + ay * h};
        b2Vec2 v[4];
        for (int i = 0; i < 4; ++i) v[i].Set(static_cast<float>(p.points[i].x()), static_cast<float>(p.points[i].y()));
        polygon.Set(v, 4);
        fd.shape = &polygon;
      }
      index.add(p, k);
      fixtures.push_back(body->CreateFixture(&fd));
    }
    index.finalize(4.7);
    std::vector<int> got, want;
    for (int q = 0; q < 3000; ++q) {
      const Vec2 c(offset + rng.uniform(-35, 35), 0.5 * offset + rng.uniform(-35, 35));
      const double r = rng.uniform(0.3, 6.0);  // within a cell and beyond it
      index.gather(c, r, got);
      want.clear();
      Collect cb;
      cb.out = &want;
      b2AABB box;
      box.lowerBound.Set(static_cast<float>(c.x() - r), static_cast<float>(c.y() - r));
      box.upperBound.Set(static_cast<float>(c.x() + r), static_cast<float>(c.y() + r));
      ref.QueryAABB(&cb, box);
      std::sort(want.begin(), want.end());
      ASSERT_EQ(got, want) << "query " << q;

      const int rays = 3 + static_cast<int>(rng.next() % 62);
      std::vector<Vec2> dirs(rays);
      for (int k = 0; k < rays; ++k) dirs[k] = Vec2(std::cos(2 * M_PI * k / rays), std::sin(2 * M_PI * k / rays));
      ObstacleWorld::Around around;
      index.around(c, r, around);
      std::vector<double> ring(rays, 3.0);
      index.castRing(around, dirs.data(), rays, [&](int k, double f) { ring[k] = f; });
      for (int k = 0; k < rays; ++k) {
        const Vec2 to = c + dirs[k] * r;
        b2RayCastInput in;
        in.p1.Set(static_cast<float>(c.x()), static_cast<float>(c.y()));
        in.p2.Set(static_cast<float>(to.x()), static_cast<float>(to.y()));
        in.maxFraction = 1.0f;
        double best = 2.0;
        for (int piece : want) {
          b2RayCastOutput hit;
          if (fixtures[piece]->RayCast(&hit, in, 0) && hit.fraction < best) {
            best = hit.fraction;
            in.maxFraction = hit.fraction;
          }
        }
        ASSERT_EQ(ring[k], best <= 1.0 ? best : 3.0) << "query " << q << " ray " << k;
        // Line of sight over a shorter segment along the same ray.
        const double length = rng.uniform(0.0, r);
        const Vec2 end = c + dirs[k] * length;
        in.p2.Set(static_cast<float>(end.x()), static_cast<float>(end.y()));
        in.maxFraction = 1.0f;
        bool blocked = false;
        for (int piece : want) {
          b2RayCastOutput hit;
          if (fixtures[piece]->RayCast(&hit, in, 0)) blocked = true;
        }
        ASSERT_EQ(index.blocked(around, end, (end - c).norm()), blocked) << "query " << q << " ray " << k;
      }
    }
  }
}
