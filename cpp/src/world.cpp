// The world: owns robots, obstacles and their Box2D mirrors, and runs one synchronous step as
// sense (perception records from a snapshot) → decide (one controller call per robot) →
// commit (integrate and move) → monitor (arrivals, collision onsets, clearances) → record.
//
// Sense, decide and integration run fused in one parallel loop: robot i is sensed, decided and
// integrated into the back buffer of the state while every other robot still reads the front
// one (the snapshot of the step's start); then the two swap contents. Nothing a robot's perception
// reads is written during that loop, so the result is the same as three separate loops, in any
// order and on any number of threads.
#include "swarmnav/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "geometry_checks.hpp"
#include "neighbour_grid.hpp"
#include "obstacle_world.hpp"
#include "swarmnav/target_controller.hpp"
#include "thread_pool.hpp"

namespace swarmnav {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::int64_t nanos(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

std::string str(const Vec2& p) {
  std::ostringstream s;
  s.precision(4);
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

const char* kTermNames[kTermCount] = {"target", "group", "obstacle", "damping"};

/// Robots per Box2D world of the kinematic mirror. Kinematic bodies never interact (no contacts),
/// so splitting them over several worlds changes no body; small worlds keep each broad-phase tree
/// small (cheap proxy moves) and step in parallel.
constexpr int kMirrorShard = 128;  // 64: 2 % faster at 1e4 robots, 40 MB more at 1e5; 256: 2 % slower

/// Robots sensed, then decided, then integrated as one block inside a parallel chunk: small enough
/// that the block's perception records are still in cache when its controllers read them.
constexpr std::int64_t kBlock = 64;

/// Per-robot monitoring state: the overlaps seen after the previous step.
struct OverlapState {
  std::vector<int> robots;     // partners j > i currently overlapping
  std::vector<int> obstacles;  // obstacle indices currently overlapping
};

/// Scratch of one parallel chunk.
struct Scratch {
  std::vector<int> near, now;
  ObstacleWorld::Around around;
  std::vector<NeighbourReading> candidates;
  std::vector<Vec2> candidate_positions;
};

/// This thread's scratch, kept across steps (its buffers stay allocated: no allocation per step).
/// Only ever used by one chunk at a time on its thread; it holds nothing between uses.
Scratch& threadScratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

struct World::Impl {
  WorldDef def;
  std::vector<RobotDef> robots;
  std::vector<double> pos, vel;            // row-major N×2: the state now
  std::vector<double> pos_back, vel_back;  // the other buffer: after a step, the state it sensed
  std::vector<double> radius;              // body radii, for the grid
  std::vector<ObstacleDef> obstacles;
  std::vector<ObstaclePiece> pieces;
  ObstacleWorld obstacle_world;
  std::shared_ptr<const Controller> controller = std::make_shared<TargetController>();
  ThreadPool pool;

  // Box2D mirror of the robots as kinematic bodies, in worlds of their own (kMirrorShard each).
  std::vector<std::unique_ptr<b2World>> robot_worlds;
  std::vector<b2Body*> bodies;

  // Sense buffers, one per robot, reused every step (capacity stays allocated).
  // (pos_back/vel_back and these hold the last step's perception after a commit: perceptionOf.)
  std::vector<std::vector<NeighbourReading>> neighbours;
  std::vector<std::vector<ObstacleReading>> readings;
  std::map<int, std::vector<Vec2>> ray_tables;  // ray count → unit directions
  std::vector<const std::vector<Vec2>*> ray_table_of;
  std::vector<RobotMemory> memories;
  std::vector<Decision> decisions;
  NeighbourGrid grid;
  double cell = 1.0;
  bool sensed = false;  // the sense buffers hold what the last step sensed (else: on demand)

  // Monitoring. The monitor of a step runs fused into the next step's loop (it reads the same
  // snapshot that step senses), or on its own when step() returns.
  struct BlockSummary {
    double rr = 1e300, ro = 1e300;  // smallest clearances in the block
    int arrived = 0;                // robots of the block arrived so far
    bool events = false;            // some robot of the block has collision onsets
    bool monitored = false;
  };
  std::vector<BlockSummary> blocks;
  bool monitor_pending = false;
  double monitor_bound_rr = 1e300, monitor_bound_ro = 1e300;  // the run's minima before this monitor
  double max_radius = 0.0;
  std::vector<OverlapState> overlaps;
  std::vector<std::vector<CollisionEvent>> new_collisions;  // per robot, this step
  std::vector<double> clear_rr, clear_ro;                   // per robot, this step
  std::vector<std::int64_t> arrival;
  std::vector<CollisionEvent> collisions;
  Outcome outcome;
  PhaseTimes times;

  // Recording.
  std::vector<double> frame_pos, frame_vel, frame_time;
  std::vector<float> frame_pos32, frame_vel32;
  std::vector<std::uint8_t> frame_event;
  std::vector<float> frame_weights, frame_terms, frame_forces;
  std::int64_t frames = 0;

  std::int64_t step = 0;
  bool started = false;

  explicit Impl(const WorldDef& d) : def(d), pool(d.threads) {}

  int n() const { return static_cast<int>(robots.size()); }
  Vec2 q(int i) const { return Vec2(pos[2 * i], pos[2 * i + 1]); }
  Vec2 p(int i) const { return Vec2(vel[2 * i], vel[2 * i + 1]); }

  void start();
  void senseRobot(int i, Scratch& s);
  void decideRobot(int i);
  void integrateRobot(int i);
  void monitorRobot(int i, Scratch& s);
  void monitorBlock(std::int64_t block, Scratch& s);
  /// The step's parallel loop, block by block: monitor the state (when a monitor is pending),
  /// then sense, decide and integrate. Throws only after the monitor is complete.
  /// tail: seconds of the serial monitor reduction and recording at its end.
  void fusedLoop(bool monitor_first, PhaseTimes& thread_share, double& tail);
  void commit(PhaseTimes& thread_share);
  void monitorAll();      // the pending monitor on its own
  void reduceMonitor();   // serial, in robot order
  void record();               // the frame of the current state, when due
  void recordIntrospection();  // the decisions behind it (right after they were made)
  Perception perception(int i, const double* P, const double* V) const;
};

World::World(const WorldDef& def) {
  if (!(std::isfinite(def.dt) && def.dt > 0))
    throw std::invalid_argument("world.dt: must be a finite number > 0 (got " + std::to_string(def.dt) + ")");
  if (def.threads < 0 || def.threads > 1024)
    throw std::invalid_argument("world.threads: must be 0 (all cores) to 1024 (got " +
                                std::to_string(def.threads) + ")");
  if (def.record_every < 0)
    throw std::invalid_argument("world.record_every: must be >= 0 (got " +
                                std::to_string(def.record_every) + ")");
  impl_ = std::make_unique<Impl>(def);
}

World::~World() = default;

int World::addObstacle(const ObstacleDef& def) {
  if (impl_->started) throw std::logic_error("addObstacle: the world has already started");
  ObstacleDef named = def;
  const int index = static_cast<int>(impl_->obstacles.size());
  if (named.name.empty()) named.name = "obstacles[" + std::to_string(index) + "]";
  validateObstacle(named);
  for (auto& piece : toPieces(named, index)) {
    impl_->obstacle_world.add(piece, static_cast<int>(impl_->pieces.size()));
    impl_->pieces.push_back(std::move(piece));
  }
  impl_->obstacles.push_back(std::move(named));
  return index;
}

int World::addRobot(const RobotDef& r) {
  if (impl_->started) throw std::logic_error("addRobot: the world has already started");
  const int index = impl_->n();
  const std::string who = "robot " + std::to_string(index);
  auto bad = [&](const std::string& why) { throw std::invalid_argument(who + ": " + why); };
  auto inRange = [](const Vec2& v) {
    return finite(v) && std::abs(v.x()) < kMaxCoordinate && std::abs(v.y()) < kMaxCoordinate;
  };
  if (!inRange(r.position)) bad("position " + str(r.position) + " is not finite or beyond ±1e6 m");
  if (!finite(r.velocity)) bad("velocity is not finite");
  if (!inRange(r.target)) bad("target " + str(r.target) + " is not finite or beyond ±1e6 m");
  if (!(std::isfinite(r.radius) && r.radius >= 0.01)) bad("radius must be >= 0.01 m (got " + std::to_string(r.radius) + ")");
  if (!(std::isfinite(r.max_speed) && r.max_speed > 0)) bad("max_speed must be > 0 (got " + std::to_string(r.max_speed) + ")");
  if (!(std::isfinite(r.vision_radius) && r.vision_radius > 0)) bad("vision_radius must be > 0 (got " + std::to_string(r.vision_radius) + ")");
  if (!(std::isfinite(r.goal_radius) && r.goal_radius > 0)) bad("goal_radius must be > 0 (got " + std::to_string(r.goal_radius) + ")");
  if (r.rays < 3 || r.rays > 4096) bad("rays must be 3 to 4096 (got " + std::to_string(r.rays) + ")");
  if (r.group < 0) bad("group must be >= 0");
  if (r.max_speed * impl_->def.dt >= r.radius)
    bad("max_speed × dt = " + std::to_string(r.max_speed * impl_->def.dt) +
        " m per step reaches the robot's radius " + std::to_string(r.radius) +
        " m: collisions could be stepped over; lower dt or max_speed");
  impl_->robots.push_back(r);
  const Vec2 v0 = clampNorm(r.velocity, r.max_speed);
  impl_->pos.insert(impl_->pos.end(), {r.position.x(), r.position.y()});
  impl_->vel.insert(impl_->vel.end(), {v0.x(), v0.y()});
  impl_->radius.push_back(r.radius);
  return index;
}

void World::setController(std::shared_ptr<const Controller> controller) {
  if (!controller) throw std::invalid_argument("setController: controller is null");
  impl_->controller = std::move(controller);
}

void World::freeze() {
  if (!impl_->started) impl_->start();
}

bool World::frozen() const { return impl_->started; }

void World::checkStart() const {
  const Impl& m = *impl_;
  NeighbourGrid grid;
  double cell = 0.02;
  for (const auto& r : m.robots) cell = std::max(cell, 2 * r.radius);
  grid.build(m.pos.data(), m.n(), cell);
  std::vector<int> near;
  for (int i = 0; i < m.n(); ++i) {
    const Vec2 qi = m.q(i);
    grid.forEachNear(qi, [&](int j) {
      if (j <= i) return;
      if ((m.q(j) - qi).norm() < m.robots[i].radius + m.robots[j].radius)
        throw std::invalid_argument("robot " + std::to_string(i) + " at " + str(qi) + " overlaps robot " +
                                    std::to_string(j) + " at " + str(m.q(j)) + " at the start");
    });
    m.obstacle_world.gather(qi, m.robots[i].radius, near);
    for (int k : near)
      if (signedDistance(m.pieces[k], qi) < m.robots[i].radius)
        throw std::invalid_argument("robot " + std::to_string(i) + " at " + str(qi) + " overlaps " +
                                    m.obstacles[m.pieces[k].obstacle].name + " at the start");
  }
}

void World::Impl::start() {
  const int N = n();
  cell = 0.02;
  for (const auto& r : robots) cell = std::max({cell, r.vision_radius, 2 * r.radius});
  neighbours.resize(N);
  readings.resize(N);
  memories.resize(N);
  decisions.resize(N);
  overlaps.resize(N);
  new_collisions.resize(N);
  clear_rr.assign(N, 1e300);
  clear_ro.assign(N, 1e300);
  arrival.assign(N, -1);
  pos_back.assign(pos.size(), 0.0);
  blocks.assign(static_cast<std::size_t>((N + kBlock - 1) / kBlock), BlockSummary{});
  for (const auto& r : robots) max_radius = std::max(max_radius, r.radius);
  vel_back.assign(vel.size(), 0.0);
  ray_table_of.resize(N);
  for (int i = 0; i < N; ++i) {
    const int rays = robots[i].rays;
    auto it = ray_tables.find(rays);
    if (it == ray_tables.end()) {
      std::vector<Vec2> dirs(rays);
      for (int k = 0; k < rays; ++k) {
        const double a = 2 * M_PI * k / rays;
        dirs[k] = Vec2(std::cos(a), std::sin(a));
      }
      it = ray_tables.emplace(rays, std::move(dirs)).first;
    }
    ray_table_of[i] = &it->second;
  }
  if (def.robot_bodies) {
    bodies.resize(N);
    for (int i = 0; i < N; ++i) {
      if (i % kMirrorShard == 0) robot_worlds.push_back(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f)));
      b2BodyDef bd;
      bd.type = b2_kinematicBody;
      bd.position.Set(static_cast<float>(pos[2 * i]), static_cast<float>(pos[2 * i + 1]));
      bd.linearVelocity.Set(static_cast<float>(vel[2 * i]), static_cast<float>(vel[2 * i + 1]));
      bd.userData.pointer = static_cast<uintptr_t>(i);
      bodies[i] = robot_worlds.back()->CreateBody(&bd);
      b2CircleShape shape;
      shape.m_radius = static_cast<float>(robots[i].radius);
      bodies[i]->CreateFixture(&shape, 1.0f);
    }
  }
  // Obstacle cells a little larger than the vision radius: one cell list then answers every query.
  obstacle_world.finalize(1.05 * cell + 0.5);
  started = true;
  grid.build(pos.data(), N, cell, vel.data(), radius.data());
  monitorAll();  // the start state counts too (it should be clean: checkStart)
  record();
}

void World::Impl::senseRobot(int i, Scratch& s) {
  const RobotDef& r = robots[i];
  const Vec2 qi = q(i), pi = p(i);
  const double vision = r.vision_radius;
  ObstacleWorld::Around& near = s.around;
  obstacle_world.around(qi, vision, near);  // every piece a ray or a line of sight could hit

  // Every candidate of the 3×3 cells is written, and kept only if within vision: no branch to
  // mispredict per candidate. Then the line of sight thins the kept ones (visit order throughout).
  auto& tmp = s.candidates;
  auto& where = s.candidate_positions;
  std::size_t kept = 0;
  const double vision2 = vision * vision;
  grid.forEachNearSlot(qi, [&](const NeighbourGrid::Slot& o) {
    if (kept == tmp.size()) tmp.resize(2 * tmp.size() + 16), where.resize(tmp.size());
    const Vec2 qj(o.x, o.y);
    where[kept] = qj;
    const Vec2 d = qj - qi;
    const double dist2 = d.squaredNorm();
    NeighbourReading& c = tmp[kept];
    c.offset = d;
    c.relative_velocity = Vec2(o.vx, o.vy) - pi;
    c.distance = dist2;  // the square for now
    kept += (o.index != i) & (dist2 <= vision2) & (dist2 != 0.0);
  });
  auto& nb = neighbours[i];
  nb.clear();
  const bool los = def.line_of_sight && !near.empty();
  for (std::size_t k = 0; k < kept; ++k) {
    NeighbourReading c = tmp[k];
    c.distance = std::sqrt(c.distance);
    if (los && obstacle_world.blocked(near, where[k], c.distance)) continue;
    nb.push_back(c);
  }
  // Canonical order, so that the sums in the controller never depend on robot indices.
  std::sort(nb.begin(), nb.end(), [](const NeighbourReading& a, const NeighbourReading& b) {
    return a.offset.x() != b.offset.x() ? a.offset.x() < b.offset.x() : a.offset.y() < b.offset.y();
  });

  auto& rd = readings[i];
  rd.clear();
  if (near.empty()) return;  // nothing within range: every ray would miss
  const auto& dirs = *ray_table_of[i];
  obstacle_world.castRing(near, dirs.data(), r.rays, [&](int k, double f) {
    rd.push_back({dirs[k] * (f * vision), f * vision, k});
  });
}

Perception World::Impl::perception(int i, const double* P, const double* V) const {
  const RobotDef& r = robots[i];
  Perception pc;
  pc.position = Vec2(P[2 * i], P[2 * i + 1]);
  pc.velocity = Vec2(V[2 * i], V[2 * i + 1]);
  pc.target = r.target;
  pc.goal_radius = r.goal_radius;
  pc.radius = r.radius;
  pc.max_speed = r.max_speed;
  pc.vision_radius = r.vision_radius;
  pc.rays = r.rays;
  pc.dt = def.dt;
  pc.neighbours = {neighbours[i].data(), neighbours[i].size()};
  pc.obstacles = {readings[i].data(), readings[i].size()};
  return pc;
}

void World::Impl::decideRobot(int i) {
  decisions[i] = controller->decide(perception(i, pos.data(), vel.data()), memories[i]);
}

void World::Impl::integrateRobot(int i) {
  // Semi-implicit Euler (SPEC section 2): p ← clamp(p + u·dt, v_max); q ← q + p·dt, into the back buffer.
  const double dt = def.dt;
  const Vec2 v = clampNorm(p(i) + decisions[i].force * dt, robots[i].max_speed);
  vel_back[2 * i] = v.x();
  vel_back[2 * i + 1] = v.y();
  pos_back[2 * i] = pos[2 * i] + v.x() * dt;
  pos_back[2 * i + 1] = pos[2 * i + 1] + v.y() * dt;
}

void World::Impl::fusedLoop(bool monitor_first, PhaseTimes& share, double& tail) {
  std::atomic<std::int64_t> monitor_ns{0}, sense_ns{0}, decide_ns{0}, commit_ns{0};
  std::atomic<int> first_bad{INT_MAX};
  const std::int64_t nblocks = static_cast<std::int64_t>(blocks.size());
  sensed = false;  // the back buffer is being overwritten: until commit, perceptionOf re-senses
  if (monitor_first) {
    for (auto& blk : blocks) blk.monitored = false;
    monitor_bound_rr = outcome.min_clearance_robot_robot;
    monitor_bound_ro = outcome.min_clearance_robot_obstacle;
  }
  std::exception_ptr failure;
  try {
    pool.parallelFor(
        nblocks,
        [&](std::int64_t b, std::int64_t e) {
          Scratch& s = threadScratch();
          std::int64_t ns[4] = {0, 0, 0, 0};
          int bad = INT_MAX;
          for (std::int64_t blk = b; blk < e; ++blk) {
            const std::int64_t lo = blk * kBlock, hi = std::min<std::int64_t>(n(), lo + kBlock);
            const auto t0 = Clock::now();
            if (monitor_first) monitorBlock(blk, s);
            const auto t1 = Clock::now();
            for (std::int64_t i = lo; i < hi; ++i) senseRobot(static_cast<int>(i), s);
            const auto t2 = Clock::now();
            for (std::int64_t i = lo; i < hi; ++i) decideRobot(static_cast<int>(i));
            const auto t3 = Clock::now();
            for (std::int64_t i = lo; i < hi; ++i) {
              if (finite(decisions[i].force)) integrateRobot(static_cast<int>(i));
              else bad = std::min(bad, static_cast<int>(i));
            }
            const auto t4 = Clock::now();
            ns[0] += nanos(t0, t1), ns[1] += nanos(t1, t2), ns[2] += nanos(t2, t3), ns[3] += nanos(t3, t4);
          }
          monitor_ns += ns[0], sense_ns += ns[1], decide_ns += ns[2], commit_ns += ns[3];
          for (int cur = first_bad.load(); bad < cur && !first_bad.compare_exchange_weak(cur, bad);) {
          }
        },
        1);
  } catch (...) {
    failure = std::current_exception();  // a controller threw: finish the monitor first
  }
  tail = 0.0;
  if (monitor_first) {
    const auto t0 = Clock::now();
    Scratch s;
    for (std::int64_t blk = 0; blk < nblocks; ++blk)
      if (!blocks[blk].monitored) monitorBlock(blk, s);
    reduceMonitor();
    record();  // the frame of the state this loop sensed
    monitor_pending = false;
    tail = seconds(t0, Clock::now());
  }
  if (failure) std::rethrow_exception(failure);
  const int i = first_bad.load();
  if (i != INT_MAX) {
    const Decision& d = decisions[i];
    std::string culprit = "the total";
    for (int k = 0; k < kTermCount; ++k)
      if (!finite(d.terms[k]) || !std::isfinite(d.weights[k])) {
        culprit = std::string("term '") + kTermNames[k] + "' = " + str(d.terms[k]);
        break;
      }
    throw std::runtime_error("robot " + std::to_string(i) + " at step " + std::to_string(step + 1) +
                             ": the force is not finite (" + culprit + ") at position " + str(q(i)));
  }
  const double total = static_cast<double>(monitor_ns + sense_ns + decide_ns + commit_ns);
  share.monitor = total > 0 ? monitor_ns / total : 0.0;
  share.sense = total > 0 ? sense_ns / total : 1.0;
  share.decide = total > 0 ? decide_ns / total : 0.0;
  share.commit = total > 0 ? commit_ns / total : 0.0;
}

void World::Impl::commit(PhaseTimes& share) {
  // The integrated state becomes the state; the old one stays behind as what this step sensed.
  // Swap contents, not buffers: Python holds views of pos and vel, which must stay live.
  std::swap_ranges(pos.begin(), pos.end(), pos_back.begin());
  std::swap_ranges(vel.begin(), vel.end(), vel_back.begin());
  sensed = true;
  ++step;
  // The Box2D mirror (one task per shard) and the neighbour grid of the new state (one task)
  // are independent: they run side by side.
  const std::int64_t shards = static_cast<std::int64_t>(robot_worlds.size());
  std::atomic<std::int64_t> mirror_ns{0}, grid_ns{0};
  pool.parallelFor(
      shards + 1,
      [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t task = b; task < e; ++task) {
          const auto t0 = Clock::now();
          if (task == 0) {
            grid.build(pos.data(), n(), cell, vel.data(), radius.data());
            grid_ns += nanos(t0, Clock::now());
            continue;
          }
          const std::int64_t w = task - 1;
          const int lo = static_cast<int>(w) * kMirrorShard, hi = std::min(n(), lo + kMirrorShard);
          // Each body is put where its robot is (float32 of the exact state: no drift) with the
          // robot's velocity; a zero-length Step then brings the broad phase up to date. Cheaper
          // than letting Box2D integrate: no island per body, no profiling timers per island.
          for (int i = lo; i < hi; ++i) {
            bodies[i]->SetTransform(b2Vec2(static_cast<float>(pos[2 * i]), static_cast<float>(pos[2 * i + 1])), 0.0f);
            bodies[i]->SetLinearVelocity(b2Vec2(static_cast<float>(vel[2 * i]), static_cast<float>(vel[2 * i + 1])));
          }
          robot_worlds[w]->Step(0.0f, 1, 1);
          mirror_ns += nanos(t0, Clock::now());
        }
      },
      1);
  const double total = static_cast<double>(mirror_ns + grid_ns);
  share.commit = total > 0 ? mirror_ns / total : 0.0;
  share.monitor = total > 0 ? grid_ns / total : 1.0;
  monitor_pending = true;
}

void World::Impl::monitorRobot(int i, Scratch& s) {
  const RobotDef& r = robots[i];
  const Vec2 qi = q(i);
  auto& st = overlaps[i];
  auto& events = new_collisions[i];
  events.clear();

  // Clearances feed only the run's minima, so a pair or a piece that surely lies farther than
  // the minimum so far (and does not overlap) can be skipped without changing any result:
  // robot i's own clearance is then exact below that bound, and the minima exact everywhere.
  std::vector<int>& now = s.now;
  now.clear();
  double rr = 1e300;
  const double bound_rr = std::max(monitor_bound_rr, 0.0);
  grid.forEachNearSlotWithin(qi, bound_rr + r.radius + max_radius, [&](const NeighbourGrid::Slot& o) {
    if (o.index <= i) return;
    const Vec2 d = Vec2(o.x, o.y) - qi;
    const double d2 = d.squaredNorm();
    const double reach = bound_rr + r.radius + o.radius;
    if (d2 > reach * reach * (1 + 1e-9)) return;  // gap > bound: neither the minimum nor an overlap
    const double gap = d.norm() - r.radius - o.radius;
    rr = std::min(rr, gap);
    if (gap < 0) now.push_back(o.index);
  });
  std::sort(now.begin(), now.end());
  for (int j : now)
    if (!std::binary_search(st.robots.begin(), st.robots.end(), j)) events.push_back({step, false, i, j});
  if (now != st.robots) st.robots = now;
  clear_rr[i] = rr;

  now.clear();
  double ro = 1e300;
  // Within the vision radius, and never less than the body: an overlap is seen whatever the robot sees.
  const double square = std::max(r.vision_radius, r.radius);
  const double reach_ro = std::max(monitor_bound_ro, 0.0) + r.radius;
  if (reach_ro + ObstacleWorld::slack(std::abs(qi.x()) + std::abs(qi.y()) + square) < square)
    // Every piece that can come within the bound lies inside the square: test those alone.
    obstacle_world.gatherWithin(qi, reach_ro, s.near);
  else
    obstacle_world.gather(qi, square, s.near);
  for (int k : s.near) {
    const double gap = signedDistance(pieces[k], qi) - r.radius;
    ro = std::min(ro, gap);
    if (gap < 0) now.push_back(pieces[k].obstacle);
  }
  std::sort(now.begin(), now.end());
  now.erase(std::unique(now.begin(), now.end()), now.end());
  for (int o : now)
    if (!std::binary_search(st.obstacles.begin(), st.obstacles.end(), o)) events.push_back({step, true, i, o});
  if (now != st.obstacles) st.obstacles = now;
  clear_ro[i] = ro;

  if (arrival[i] < 0 && (qi - r.target).norm() <= r.goal_radius) arrival[i] = step;
}

void World::Impl::monitorBlock(std::int64_t block, Scratch& s) {
  BlockSummary& blk = blocks[block];
  blk = BlockSummary{};
  const int lo = static_cast<int>(block * kBlock), hi = std::min(n(), lo + static_cast<int>(kBlock));
  for (int i = lo; i < hi; ++i) {
    monitorRobot(i, s);
    blk.rr = std::min(blk.rr, clear_rr[i]);
    blk.ro = std::min(blk.ro, clear_ro[i]);
    blk.arrived += arrival[i] >= 0;
    blk.events = blk.events || !new_collisions[i].empty();
  }
  blk.monitored = true;
}

void World::Impl::monitorAll() {
  monitor_bound_rr = outcome.min_clearance_robot_robot;
  monitor_bound_ro = outcome.min_clearance_robot_obstacle;
  pool.parallelFor(
      static_cast<std::int64_t>(blocks.size()),
      [&](std::int64_t b, std::int64_t e) {
        Scratch& s = threadScratch();
        for (std::int64_t blk = b; blk < e; ++blk) monitorBlock(blk, s);
      },
      1);
  reduceMonitor();
  monitor_pending = false;
}

void World::Impl::reduceMonitor() {
  // Serial reduction in robot order: the log and the counters never depend on threads.
  // (The minima and the count are exact whatever the grouping.)
  int arrived = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const BlockSummary& blk = blocks[b];
    if (blk.events) {
      const int lo = static_cast<int>(b * kBlock), hi = std::min(n(), lo + static_cast<int>(kBlock));
      for (int i = lo; i < hi; ++i)
        for (const auto& ev : new_collisions[i]) {
          collisions.push_back(ev);
          ++(ev.with_obstacle ? outcome.robot_obstacle_collisions : outcome.robot_robot_collisions);
        }
    }
    outcome.min_clearance_robot_robot = std::min(outcome.min_clearance_robot_robot, blk.rr);
    outcome.min_clearance_robot_obstacle = std::min(outcome.min_clearance_robot_obstacle, blk.ro);
    arrived += blk.arrived;
  }
  outcome.arrived = arrived;
  outcome.steps = step;
}

void World::Impl::record() {
  if (def.record_every <= 0 || step % def.record_every != 0) return;
  if (def.record_float32) {
    frame_pos32.insert(frame_pos32.end(), pos.begin(), pos.end());
    if (def.record_velocities) frame_vel32.insert(frame_vel32.end(), vel.begin(), vel.end());
  } else {
    frame_pos.insert(frame_pos.end(), pos.begin(), pos.end());
    if (def.record_velocities) frame_vel.insert(frame_vel.end(), vel.begin(), vel.end());
  }
  frame_time.push_back(step * def.dt);
  if (step == 0) recordIntrospection();  // frame 0 has no decision behind it
  ++frames;
}

void World::Impl::recordIntrospection() {
  if (!def.introspection || def.record_every <= 0 || step % def.record_every != 0) return;
  const int N = n();
  const bool fresh = step > 0;  // frame 0 has no decision behind it
  for (int i = 0; i < N; ++i) {
    const Decision d = fresh ? decisions[i] : Decision{};
    frame_event.push_back(static_cast<std::uint8_t>(d.event));
    for (int t = 0; t < kTermCount; ++t) frame_weights.push_back(static_cast<float>(d.weights[t]));
    for (int t = 0; t < kTermCount; ++t) {
      frame_terms.push_back(static_cast<float>(d.terms[t].x()));
      frame_terms.push_back(static_cast<float>(d.terms[t].y()));
    }
    frame_forces.push_back(static_cast<float>(d.force.x()));
    frame_forces.push_back(static_cast<float>(d.force.y()));
  }
}

std::int64_t World::step(std::int64_t count, const std::function<bool()>& keep_going) {
  Impl& m = *impl_;
  if (!m.started) m.start();
  std::int64_t done = 0;
  auto account = [&](double wall, const PhaseTimes& share) {
    m.times.monitor += wall * share.monitor;
    m.times.sense += wall * share.sense;
    m.times.decide += wall * share.decide;
    m.times.commit += wall * share.commit;
  };
  for (; done < count; ++done) {
    if (keep_going && !keep_going()) break;
    const auto t0 = Clock::now();
    PhaseTimes loop_share, commit_share;
    double tail = 0.0;
    try {
      m.fusedLoop(m.monitor_pending, loop_share, tail);
    } catch (...) {
      m.times.monitor += seconds(t0, Clock::now());
      throw;
    }
    const auto t1 = Clock::now();
    m.commit(commit_share);
    m.recordIntrospection();  // the decisions behind the frame of the new state, before the next overwrite
    const auto t2 = Clock::now();
    // The fused loop's wall time, less the serial monitor reduction and recording at its end.
    account(seconds(t0, t1) - tail, loop_share);
    m.times.monitor += tail;
    account(seconds(t1, t2), commit_share);
  }
  if (m.monitor_pending) {  // the last step's monitor and frame: outcome is complete on return
    const auto t0 = Clock::now();
    m.monitorAll();
    m.record();
    m.times.monitor += seconds(t0, Clock::now());
  }
  return done;
}

int World::robotCount() const { return impl_->n(); }
int World::obstacleCount() const { return static_cast<int>(impl_->obstacles.size()); }
int World::threadCount() const { return impl_->pool.size(); }
double World::dt() const { return impl_->def.dt; }
double World::time() const { return impl_->step * impl_->def.dt; }
std::int64_t World::stepCount() const { return impl_->step; }
const double* World::positions() const { return impl_->pos.data(); }
const double* World::velocities() const { return impl_->vel.data(); }
const std::vector<std::int64_t>& World::arrivalSteps() const { return impl_->arrival; }
const std::vector<CollisionEvent>& World::collisions() const { return impl_->collisions; }
const Outcome& World::outcome() const { return impl_->outcome; }
const PhaseTimes& World::phaseTimes() const { return impl_->times; }
const RobotDef& World::robot(int i) const { return impl_->robots.at(i); }
const ObstacleDef& World::obstacle(int i) const { return impl_->obstacles.at(i); }
const std::vector<ObstaclePiece>& World::obstaclePieces() const { return impl_->pieces; }
const std::vector<RobotMemory>& World::memories() const { return impl_->memories; }

std::vector<double> World::mirrorPositions() const {
  const Impl& m = *impl_;
  std::vector<double> out;
  out.reserve(2 * m.bodies.size());
  for (const b2Body* b : m.bodies) out.insert(out.end(), {b->GetPosition().x, b->GetPosition().y});
  return out;
}

Perception World::perceptionOf(int i) {
  Impl& m = *impl_;
  if (i < 0 || i >= m.n()) throw std::out_of_range("robot index " + std::to_string(i) + " out of range");
  if (!m.started) m.start();
  if (m.sensed) return m.perception(i, m.pos_back.data(), m.vel_back.data());  // what the last step sensed
  Scratch s;
  m.senseRobot(i, s);  // step 0: sense the current state (the first step re-senses everyone anyway)
  return m.perception(i, m.pos.data(), m.vel.data());
}

std::vector<std::pair<int, int>> World::sightPairs(const double* positions) const {
  const Impl& m = *impl_;
  NeighbourGrid grid;
  double cell = 0.02;
  for (const auto& r : m.robots) cell = std::max(cell, r.vision_radius);
  grid.build(positions, m.n(), cell);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> near;
  for (int i = 0; i < m.n(); ++i) {
    const Vec2 qi(positions[2 * i], positions[2 * i + 1]);
    bool gathered = false;
    grid.forEachNear(qi, [&](int j) {
      if (j <= i) return;
      const Vec2 qj(positions[2 * j], positions[2 * j + 1]);
      const double d = (qj - qi).norm();
      if (d > std::max(m.robots[i].vision_radius, m.robots[j].vision_radius)) return;
      if (m.def.line_of_sight) {
        if (!gathered) m.obstacle_world.gather(qi, cell, near), gathered = true;
        if (!near.empty() && m.obstacle_world.rayCast(near, qi, qj) <= 1.0) return;
      }
      pairs.emplace_back(i, j);
    });
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

double World::meanNeighbours() const {
  std::size_t s = 0;
  for (const auto& v : impl_->neighbours) s += v.size();
  return impl_->n() ? double(s) / impl_->n() : 0.0;
}
double World::meanRayHits() const {
  std::size_t s = 0;
  for (const auto& v : impl_->readings) s += v.size();
  return impl_->n() ? double(s) / impl_->n() : 0.0;
}

std::int64_t World::frameCount() const { return impl_->frames; }
const std::vector<double>& World::framePositions() const { return impl_->frame_pos; }
const std::vector<double>& World::frameVelocities() const { return impl_->frame_vel; }
const std::vector<float>& World::framePositionsF32() const { return impl_->frame_pos32; }
const std::vector<float>& World::frameVelocitiesF32() const { return impl_->frame_vel32; }
const std::vector<double>& World::frameTimes() const { return impl_->frame_time; }
const std::vector<std::uint8_t>& World::frameEvents() const { return impl_->frame_event; }
const std::vector<float>& World::frameWeights() const { return impl_->frame_weights; }
const std::vector<float>& World::frameTerms() const { return impl_->frame_terms; }
const std::vector<float>& World::frameForces() const { return impl_->frame_forces; }
std::vector<std::string> World::eventNames() const { return impl_->controller->eventNames(); }

std::uint64_t World::recordingBytes(std::int64_t steps) const {
  const Impl& m = *impl_;
  const std::int64_t k = m.def.record_every;
  if (k <= 0 || steps < 0) return 0;
  // Frames at the multiples of k in (step, step + steps], and frame 0 if the world has not started.
  const std::int64_t from = m.step, to = m.step + steps;
  const std::uint64_t frames = static_cast<std::uint64_t>(to / k - from / k + (m.started ? 0 : 1));
  const std::uint64_t real = m.def.record_float32 ? 4 : 8;
  std::uint64_t per_robot = 2 * real + (m.def.record_velocities ? 2 * real : 0);
  if (m.def.introspection) per_robot += 1 + 16 + 32 + 8;
  return frames * (per_robot * static_cast<std::uint64_t>(m.n()) + 8);
}

std::uint64_t World::recordedBytes() const {
  const Impl& m = *impl_;
  return m.frame_pos.size() * 8 + m.frame_vel.size() * 8 + m.frame_pos32.size() * 4 + m.frame_vel32.size() * 4 +
         m.frame_time.size() * 8 + m.frame_event.size() + 4 * (m.frame_weights.size() + m.frame_terms.size() +
                                                              m.frame_forces.size());
}

}  // namespace swarmnav
