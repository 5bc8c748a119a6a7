// The world: owns robots, obstacles and their Box2D mirrors, and runs one synchronous step as
// sense (perception records from a snapshot) → decide (one controller call per robot) →
// commit (integrate and move) → monitor (arrivals, collision onsets, clearances) → record.
//
// Sense, decide and integration run fused in one parallel loop: robot i is sensed, decided and
// integrated into the back buffer of the state while every other robot still reads the front
// one (the snapshot of the step's start); then the two swap contents. Nothing a robot's perception
// reads is written during that loop, so the result is the same as three separate loops, in any
// order and on any number of threads.
//
// This file: lifecycle (settings, adding robots and obstacles, start) and the step itself. The
// phases live next to it: sensing.cpp (sense), monitor.cpp (monitor), recorder.cpp (record).
#include "engine/world.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <stdexcept>

#include "engine/actuation.hpp"
#include "engine/counter_rng.hpp"
#include "engine/errors.hpp"
#include "engine/shape_checks.hpp"
#include "engine/world_impl.hpp"

namespace swarmnav {
World::Impl::Scratch& World::Impl::threadScratch() {
  thread_local Scratch s;
  return s;
}

World::World(const WorldDef& def) {
  auto bad = [](const char* field, const std::string& why) {
    throw EngineError("world", -1, field, why, std::string("world.") + field + ": " + why);
  };
  if (!(std::isfinite(def.dt) && def.dt > 0)) bad("dt", "must be a finite number > 0 (got " + num(def.dt) + ")");
  if (def.threads < 0 || def.threads > 1024)
    bad("threads", "must be 0 (all cores) to 1024 (got " + std::to_string(def.threads) + ")");
  if (def.record_every < 0) bad("record_every", "must be >= 0 (got " + std::to_string(def.record_every) + ")");
  impl_ = std::make_unique<Impl>(def);
}

World::~World() = default;

int World::addObstacle(const ObstacleDef& def) {
  if (impl_->started) throw std::logic_error("addObstacle: the world has already started");
  ObstacleDef named = def;
  const int index = static_cast<int>(impl_->obstacles.size());
  if (named.name.empty()) named.name = "obstacles[" + std::to_string(index) + "]";
  std::vector<ObstaclePiece> pieces;
  try {
    validateObstacle(named);
    pieces = toPieces(named, index);
  } catch (const EngineError& e) {  // the checks name the obstacle; its index is known here
    throw EngineError("obstacle", index, e.field(), e.reason(), e.what());
  }
  for (auto& piece : pieces) {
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
  auto bad = [&](const char* field, const std::string& why) {
    throw EngineError("robot", index, field, why, who + ": " + why);
  };
  auto inRange = [](const Vec2& v) {
    return finite(v) && std::abs(v.x()) < kMaxCoordinate && std::abs(v.y()) < kMaxCoordinate;
  };
  if (!inRange(r.position)) bad("position", "position " + str(r.position) + " is not finite or beyond ±1e6 m");
  if (!finite(r.velocity)) bad("velocity", "velocity is not finite");
  if (!inRange(r.target)) bad("target", "target " + str(r.target) + " is not finite or beyond ±1e6 m");
  if (!(std::isfinite(r.radius) && r.radius >= 0.01)) bad("radius", "radius must be >= 0.01 m (got " + num(r.radius) + ")");
  if (!(std::isfinite(r.max_speed) && r.max_speed > 0))
    bad("max_speed", "max_speed must be > 0 (got " + num(r.max_speed) + ")");
  if (!(std::isfinite(r.vision_radius) && r.vision_radius > 0))
    bad("vision_radius", "vision_radius must be > 0 (got " + num(r.vision_radius) + ")");
  if (!(std::isfinite(r.goal_radius) && r.goal_radius > 0))
    bad("goal_radius", "goal_radius must be > 0 (got " + num(r.goal_radius) + ")");
  if (r.rays < 3 || r.rays > 4096) bad("rays", "rays must be 3 to 4096 (got " + std::to_string(r.rays) + ")");
  if (r.group < 0) bad("group", "group must be >= 0");
  const double dt = impl_->def.dt;
  if (r.max_speed * dt >= r.radius)  // a robot must not pass through another within one step
    bad("dt", "too large: at max_speed " + num(r.max_speed) + " m/s the robot moves " + num(r.max_speed * dt) +
                  " m per step, not less than its radius " + num(r.radius) +
                  " m (collisions could be stepped over); use dt < " + num(r.radius / r.max_speed) +
                  " s or a lower max_speed");
  checkRobotModels(r, impl_->def, index);
  impl_->robots.push_back(r);
  const Vec2 v0 = clampNorm(r.velocity, r.max_speed);
  impl_->pos.insert(impl_->pos.end(), {r.position.x(), r.position.y()});
  impl_->vel.insert(impl_->vel.end(), {v0.x(), v0.y()});
  impl_->radius.push_back(r.radius);
  return index;
}

void World::setController(std::shared_ptr<const Controller> controller) {
  if (!controller) throw std::invalid_argument("setController: controller is null");
  // The robots' memories and the recording's term table come from the controller at the start.
  if (impl_->started) throw std::logic_error("setController: the world has already started");
  impl_->controller = std::move(controller);
}

void World::setSafety(const SafetySettings& settings) {
  if (impl_->started) throw std::logic_error("setSafety: the world has already started");
  if (!(std::isfinite(settings.margin) && settings.margin >= 0 && settings.margin <= 4))
    throw EngineError("world", -1, "safety_margin", "must be 0 to 4 robot radii (got " + num(settings.margin) + ")",
                      "controller.safety_margin: must be 0 to 4 robot radii (got " + num(settings.margin) + ")");
  impl_->safety = settings;
}

const SafetySettings& World::safety() const { return impl_->safety; }

void World::setBatchController(std::shared_ptr<BatchController> controller) { impl_->batch = std::move(controller); }

void World::freeze() {
  if (!impl_->started) impl_->start();
}

bool World::frozen() const { return impl_->started; }

void World::Impl::start() {
  const int N = n();
  cell = 0.02;
  for (const auto& r : robots) cell = std::max({cell, r.vision_radius, 2 * r.radius});
  neighbours.resize(N);
  readings.resize(N);
  memory = controller->makeMemory(N);
  terms = batch ? batch->terms() : controller->terms();
  decisions.resize(N);
  overlaps.resize(N);
  new_collisions.resize(N);
  clear_rr.assign(N, 1e300);
  clear_ro.assign(N, 1e300);
  arrival.assign(N, -1);
  pos_back.assign(pos.size(), 0.0);
  // Small crowds in smaller blocks (at least 16 of 8 robots or more), so that two threads share
  // the step's loop evenly; results do not depend on the blocks (the monitor's minima are exact
  // and its log is gathered in robot order).
  block = std::clamp<std::int64_t>(N / 16, 8, kBlock);
  blocks.assign(static_cast<std::size_t>((N + block - 1) / block), BlockSummary{});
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
  startModels();  // before the bodies: a unicycle's start velocity is projected onto its heading
  if (def.robot_bodies) {
    const bool seen = std::any_of(robots.begin(), robots.end(), [](const RobotDef& r) { return r.sensing.rays_hit_robots; });
    bodies.create(pos.data(), vel.data(), radius.data(), N, seen);  // rays cast against it: tight boxes
  }
  // Obstacle cells a little larger than the vision radius: one cell list then answers every query.
  obstacle_world.finalize(1.05 * cell + 0.5);
  started = true;
  grid.build(pos.data(), N, cell, vel.data(), radius.data());
  monitorAll();  // the start state counts too (it should be clean: checkStart)
  record();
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

void World::Impl::fusedLoop(bool monitor_first, PhaseTimes& share, double& tail) {
  std::atomic<std::int64_t> monitor_ns{0}, sense_ns{0}, decide_ns{0}, commit_ns{0};
  std::atomic<int> first_bad{INT_MAX};
  const std::int64_t nblocks = static_cast<std::int64_t>(blocks.size());
  sensed = false;  // the back buffer is being overwritten: until commit, perceptionOf re-senses
  const bool reuse = fresh;  // senseAll sensed this very state: sensing again would give the same
  fresh = false;
  if (monitor_first) {
    for (auto& blk : blocks) blk.monitored = false;
    monitor_bound_rr = outcome.min_clearance_robot_robot;
    monitor_bound_ro = outcome.min_clearance_robot_obstacle;
  }
  // The monitor gathers each robot's pieces within vision for the sensing that follows it.
  const bool hand_over = monitor_first && !reuse;
  std::exception_ptr failure;
  try {
    pool.parallelFor(
        nblocks,
        [&](std::int64_t b, std::int64_t e) {
          Scratch& s = threadScratch();
          std::int64_t ns[4] = {0, 0, 0, 0};
          int bad = INT_MAX;
          for (std::int64_t blk = b; blk < e; ++blk) {
            const std::int64_t lo = blk * block, hi = std::min<std::int64_t>(n(), lo + block);
            const auto t0 = Clock::now();
            if (monitor_first) monitorBlock(blk, s, hand_over ? &s.block_around : nullptr);
            const auto t1 = Clock::now();
            if (!reuse) {
              for (std::int64_t i = lo; i < hi; ++i)
                senseRobot(static_cast<int>(i), s, hand_over ? &s.block_around[i - lo] : nullptr);
            }
            const auto t2 = Clock::now();
            if (!batch) {  // a batch controller decides after the loop, for everyone at once
              for (std::int64_t i = lo; i < hi; ++i) decideRobot(static_cast<int>(i), s);
            }
            const auto t3 = Clock::now();
            if (!batch) {
              for (std::int64_t i = lo; i < hi; ++i) {
                if (finite(decisions[i].force)) integrateRobot(static_cast<int>(i), s);
                else bad = std::min(bad, static_cast<int>(i));
              }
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
  if (batch) {  // serial: one call for every robot, then the commit's integration
    const auto t0 = Clock::now();
    decideBatch();
    const auto t1 = Clock::now();
    int bad = INT_MAX;
    Scratch& s = threadScratch();
    for (int k = 0; k < n(); ++k) {
      if (finite(decisions[k].force)) integrateRobot(k, s);
      else bad = std::min(bad, k);
    }
    first_bad = bad;
    const auto t2 = Clock::now();
    decide_ns += nanos(t0, t1), commit_ns += nanos(t1, t2);
  }
  const int i = first_bad.load();
  if (i != INT_MAX) {
    const Decision& d = decisions[i];
    std::string culprit = "the total";
    for (std::size_t k = 0; k < terms.size(); ++k)
      if (!finite(d.terms[k]) || !std::isfinite(d.weights[k])) {
        culprit = "term '" + terms[k].name + "' = " + str(d.terms[k]);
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

void World::Impl::decideRobot(int i, Scratch& s) {
  const Perception pc = perception(i, pos.data(), vel.data());
  decisions[i] = controller->decideRobot(pc, *memory, i);
  if (safety.enabled) applySafety(i, pc, s);
}

void World::Impl::applySafety(int i, const Perception& pc, Scratch& s) {
  // The last stage before the commit: the robot's own record alone (control/safety.hpp). A force
  // that is not finite is left for the NaN guard to name.
  Decision& d = decisions[i];
  if (finite(d.force)) d.force = safeForce(pc, d.force, safety, s.safety);
}

void World::Impl::decideBatch() {
  const int N = n();
  batch_perceptions.resize(N);
  batch_forces.assign(N, Vec2::Zero());
  for (int i = 0; i < N; ++i) batch_perceptions[i] = perception(i, pos.data(), vel.data());
  batch->decideAll(step, step * def.dt, {batch_perceptions.data(), batch_perceptions.size()}, batch_forces.data());
  Scratch& s = threadScratch();
  for (int i = 0; i < N; ++i) {
    decisions[i] = Decision{};
    decisions[i].force = batch_forces[i];
    if (safety.enabled) applySafety(i, batch_perceptions[i], s);
  }
}

void World::Impl::integrateRobot(int i, Scratch& s) {
  // Semi-implicit Euler (SPEC section 2): p ← clamp(p + u·dt, v_max); q ← q + p·dt, into the back buffer.
  const double dt = def.dt;
  const RobotDef& r = robots[i];
  Vec2 v;
  if (!r.actuation.any() && r.kinematics.kind == Kinematics::Holonomic) {
    v = clampNorm(p(i) + decisions[i].force * dt, r.max_speed);
  } else {
    // The actuation model and the kinematics (robot_models.hpp): the commit's half of the models.
    const RobotDraws draws(def.seed, identity[i], static_cast<std::uint64_t>(step));
    v = actuate(r.actuation, &draws, p(i), decisions[i].force, dt, r.max_speed);
    if (r.kinematics.kind == Kinematics::Unicycle) {
      const UnicycleCommand c = unicycleCommand(r.kinematics, v, motion[i].heading, r.radius, r.max_speed);
      UnicycleStep st = unicycleStep(c, motion[i].heading, dt);
      if (safety.enabled) st.velocity = safeAlongHeading(i, c, st, s);
      v = st.velocity;
      motion_back[i].heading = st.heading;
    }
  }
  if (track_headings && r.kinematics.kind == Kinematics::Holonomic)
    motion_back[i].heading = v.squaredNorm() > 0 ? std::atan2(v.y(), v.x()) : motion[i].heading;
  if (r.sensing.odometry_drift > 0)
    motion_back[i].drift = driftAfterStep(r.sensing, RobotDraws(def.seed, identity[i], static_cast<std::uint64_t>(step)),
                                          motion[i].drift, dt);
  vel_back[2 * i] = v.x();
  vel_back[2 * i + 1] = v.y();
  pos_back[2 * i] = pos[2 * i] + v.x() * dt;
  pos_back[2 * i + 1] = pos[2 * i + 1] + v.y() * dt;
}

Vec2 World::Impl::safeAlongHeading(int i, const UnicycleCommand& c, const UnicycleStep& st, Scratch& s) const {
  // A unicycle moves along its new heading only, not with the velocity the safety layer chose: its
  // forward speed is held to what the same lines permit along that heading (the lines from robot
  // i's own record, rebuilt: its sense buffers are untouched until the commit).
  safetyLines(perception(i, pos.data(), vel.data()), safety, s.safety.lines);
  const Vec2 h(std::cos(st.heading), std::sin(st.heading));
  const SpeedRange r = permittedSpeedsAlong(s.safety.lines, h, robots[i].max_speed);
  const double v = r.lo > r.hi ? 0.0 : std::clamp(c.v, r.lo, r.hi);  // no speed permitted: stand
  return v * h;
}

void World::Impl::commit(PhaseTimes& share) {
  // The integrated state becomes the state; the old one stays behind as what this step sensed.
  // Swap contents, not buffers: Python holds views of pos and vel, which must stay live.
  std::swap_ranges(pos.begin(), pos.end(), pos_back.begin());
  std::swap_ranges(vel.begin(), vel.end(), vel_back.begin());
  if (motion_moves) {
    motion.swap(motion_back);
    motion_back = motion;  // robots that do not write theirs keep it
  }
  if (history.depth() > 0) history.push(pos.data(), vel.data());
  sensed = true;
  ++step;
  // The Box2D mirror (one task per shard) and the neighbour grid of the new state (one task)
  // are independent: they run side by side.
  const std::int64_t shards = static_cast<std::int64_t>(bodies.shards());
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
          bodies.sync(static_cast<int>(task - 1), pos.data(), vel.data());
          mirror_ns += nanos(t0, Clock::now());
        }
      },
      1);
  const double total = static_cast<double>(mirror_ns + grid_ns);
  share.commit = total > 0 ? mirror_ns / total : 0.0;
  share.monitor = total > 0 ? grid_ns / total : 1.0;
  monitor_pending = true;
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
const ControllerMemory* World::controllerMemory() const { return impl_->memory.get(); }
std::vector<TermInfo> World::terms() const {
  const Impl& m = *impl_;
  if (m.started) return m.terms;
  return m.batch ? m.batch->terms() : m.controller->terms();
}
std::vector<std::string> World::eventNames() const {
  return impl_->batch ? std::vector<std::string>{"batch"} : impl_->controller->eventNames();
}

std::vector<double> World::mirrorPositions() const { return impl_->bodies.positions(); }

const std::vector<Perception>& World::senseAll() {
  Impl& m = *impl_;
  if (!m.started) m.start();
  if (!m.fresh) {
    m.sensed = false;  // the buffers now hold the current state's perception, not the last step's
    m.pool.parallelFor(
        static_cast<std::int64_t>(m.n()),
        [&](std::int64_t b, std::int64_t e) {
          Impl::Scratch& s = Impl::threadScratch();
          for (std::int64_t i = b; i < e; ++i) m.senseRobot(static_cast<int>(i), s);
        },
        kBlock);
    m.fresh = true;
  }
  m.batch_perceptions.resize(m.n());
  for (int i = 0; i < m.n(); ++i) m.batch_perceptions[i] = m.perception(i, m.pos.data(), m.vel.data());
  return m.batch_perceptions;
}

Perception World::perceptionOf(int i) {
  Impl& m = *impl_;
  if (i < 0 || i >= m.n()) throw std::out_of_range("robot index " + std::to_string(i) + " out of range");
  if (!m.started) m.start();
  if (m.sensed) return m.perception(i, m.pos_back.data(), m.vel_back.data());  // what the last step sensed
  Impl::Scratch s;
  m.senseRobot(i, s);  // step 0: sense the current state (the first step re-senses everyone anyway)
  return m.perception(i, m.pos.data(), m.vel.data());
}

}  // namespace swarmnav
