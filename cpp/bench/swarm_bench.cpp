// swarm_bench: times the full step (sense → decide → commit → monitor → record) of the paper
// controller on the standard scene, and prints what a run cost and what the robots saw.
//
// Standard scene: N robots on a jittered square grid (spacing M, jitter ±0.3 m, seeded), all
// heading to one far target 1000 m beyond the grid's +x edge, through static 2×2 m boxes at
// random positions and angles, D per 100 m², over the grid's area and the strip ahead of it
// (long enough that the robots stay inside the field for the whole run). No robot starts closer
// than 0.5 m to a box: grid sites that would are skipped (the grid grows rows to hold N robots).
// Every random choice derives from --seed.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <time.h>

#include "swarmnav/control/paper_controller.hpp"
#include "swarmnav/control/target_controller.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/registry.hpp"
#include "swarmnav/control/safety.hpp"

namespace {

using namespace swarmnav;

/// CPU time of the whole process (all threads), s: steadier than wall time on a busy host.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Options {
  long robots = 10000;
  long steps = 100;
  long warmup = 5;
  int threads = 1;
  int rays = 32;
  double spacing = 2.5;
  double density = 1.0;  // boxes per 100 m²
  double ahead = -1.0;   // m of obstacle field beyond the grid's +x edge; < 0: enough for the run
  std::uint64_t seed = 1;
  int record = 0;
  bool float32 = false;
  bool bodies = true;
  bool json = false;
  bool hash = false;
  bool introspection = false;
  std::string controller = "paper";  // --controller KIND: paper, target, or a comparison method kind
  bool safety = false;       // --safety on|off: the safety layer after the controller (off: the rows before it)
  bool converge = false;     // --converge: the target at the crowd's centre instead of far ahead
  SensingDef sensing;        // --model KEY=VALUE: the robot models (all off by default)
  ActuationDef actuation;
  KinematicsDef kinematics;
  std::vector<std::string> models;  // the --model arguments as given, for the JSON
};

const char* kUsage =
    "usage: swarm_bench [--robots N] [--steps S] [--threads T] [--rays R] [--spacing M]\n"
    "                   [--obstacle-density D] [--seed K] [--warmup W] [--ahead A]\n"
    "                   [--record K] [--float32] [--no-bodies] [--hash] [--json] [--introspection]\n"
    "                   [--controller paper|target|orca|social_force|bug2|potential_field]\n"
    "                   [--safety on|off] [--model KEY=VALUE ...]\n"
    "  --robots N            robots on a jittered square grid (default 10000, >= 1)\n"
    "  --steps S             timed steps (default 100, >= 1)\n"
    "  --threads T           worker threads, 0 = all cores (default 1)\n"
    "  --rays R              range rays per robot (default 32, 3..4096)\n"
    "  --spacing M           grid spacing, m (default 2.5, >= 1.4)\n"
    "  --obstacle-density D  2x2 m boxes per 100 m^2 (default 1, 0..20)\n"
    "  --seed K              seed of the jitter and the boxes (default 1)\n"
    "  --warmup W            untimed steps before the timed ones (default 5)\n"
    "  --ahead A             obstacle field beyond the grid's +x edge, m (default: what the run needs)\n"
    "  --record K            keep a trajectory frame every K steps (default 0 = none)\n"
    "  --float32             record positions as float32 (with --record)\n"
    "  --no-bodies           no Box2D kinematic mirror of the robots (WorldDef::robot_bodies = false)\n"
    "  --hash                print a hash of the final state and of the recorded trajectory\n"
    "  --introspection       record events, weights, terms and forces too (with --record)\n"
    "  --converge            target at the crowd's centre (a converging crowd) instead of far ahead\n"
    "  --controller C        paper (default: PaperController, default parameters), target\n"
    "                        (TargetController: ignores everyone, for collision-heavy checks), or a\n"
    "                        comparison method with its defaults: orca, social_force, bug2, potential_field\n"
    "  --safety on|off       the safety layer after the controller (default off), margin 0.1 radii\n"
    "  --model KEY=VALUE     a robot model for every robot (repeatable; all off by default): the\n"
    "                        sensing keys ray_noise, ray_noise_relative, ray_dropout, ray_spurious,\n"
    "                        neighbour_position_noise, neighbour_velocity_noise, neighbour_miss,\n"
    "                        latency_steps, field_of_view, self_position_noise, self_velocity_noise,\n"
    "                        odometry_drift, rays_hit_robots (0/1); the actuation keys velocity_noise,\n"
    "                        max_acceleration, lag; kinematics=unicycle (max_angular_speed, wheel_base)\n"
    "  --json                print one JSON object instead of text\n";

[[noreturn]] void usageError(const std::string& why) {
  std::fprintf(stderr, "swarm_bench: %s\n%s", why.c_str(), kUsage);
  std::exit(2);
}

long parseInt(const std::string& flag, const char* text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi)
    usageError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
               text + "'");
  return v;
}

double parseReal(const std::string& flag, const char* text, double lo, double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
    usageError(flag + ": expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
               text + "'");
  return v;
}

/// --model KEY=VALUE: sets one robot-model value (the engine checks the ranges when robots are added).
void setModel(Options& o, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) usageError("--model: expected KEY=VALUE, got '" + text + "'");
  const std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  const std::string flag = "--model " + key;
  auto real = [&] { return parseReal(flag, value.c_str(), 0.0, 1e6); };
  SensingDef& s = o.sensing;
  ActuationDef& a = o.actuation;
  if (key == "ray_noise") s.ray_noise = real();
  else if (key == "ray_noise_relative") s.ray_noise_relative = real();
  else if (key == "ray_dropout") s.ray_dropout = real();
  else if (key == "ray_spurious") s.ray_spurious = real();
  else if (key == "neighbour_position_noise") s.neighbour_position_noise = real();
  else if (key == "neighbour_velocity_noise") s.neighbour_velocity_noise = real();
  else if (key == "neighbour_miss") s.neighbour_miss = real();
  else if (key == "latency_steps") s.latency_steps = static_cast<int>(parseInt(flag, value.c_str(), 0, 10000));
  else if (key == "field_of_view") s.field_of_view = real();
  else if (key == "self_position_noise") s.self_position_noise = real();
  else if (key == "self_velocity_noise") s.self_velocity_noise = real();
  else if (key == "odometry_drift") s.odometry_drift = real();
  else if (key == "rays_hit_robots") s.rays_hit_robots = parseInt(flag, value.c_str(), 0, 1) == 1;
  else if (key == "velocity_noise") a.velocity_noise = real();
  else if (key == "max_acceleration") a.max_acceleration = real();
  else if (key == "lag") a.lag = real();
  else if (key == "kinematics") {
    if (value != "unicycle" && value != "holonomic") usageError(flag + ": expected unicycle or holonomic, got '" + value + "'");
    o.kinematics.kind = value == "unicycle" ? Kinematics::Unicycle : Kinematics::Holonomic;
  } else if (key == "max_angular_speed") o.kinematics.max_angular_speed = real();
  else if (key == "wheel_base") o.kinematics.wheel_base = real();
  else usageError("--model: unknown key '" + key + "' (--help lists them)");
  o.models.push_back(text);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string flag = argv[k];
    auto value = [&]() -> const char* {
      if (k + 1 >= argc) usageError(flag + ": missing value");
      return argv[++k];
    };
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (flag == "--robots") o.robots = parseInt(flag, value(), 1, 10000000);
    else if (flag == "--steps") o.steps = parseInt(flag, value(), 1, 100000000);
    else if (flag == "--warmup") o.warmup = parseInt(flag, value(), 0, 100000000);
    else if (flag == "--threads") o.threads = static_cast<int>(parseInt(flag, value(), 0, 1024));
    else if (flag == "--rays") o.rays = static_cast<int>(parseInt(flag, value(), 3, 4096));
    else if (flag == "--spacing") o.spacing = parseReal(flag, value(), 1.4, 1000.0);  // jittered neighbours never overlap
    else if (flag == "--obstacle-density") o.density = parseReal(flag, value(), 0.0, 20.0);
    else if (flag == "--ahead") o.ahead = parseReal(flag, value(), 0.0, 1e5);
    else if (flag == "--seed") o.seed = static_cast<std::uint64_t>(parseInt(flag, value(), 0, 0x7fffffffffffffffL));
    else if (flag == "--record") o.record = static_cast<int>(parseInt(flag, value(), 0, 1000000000));
    else if (flag == "--float32") o.float32 = true;
    else if (flag == "--no-bodies") o.bodies = false;
    else if (flag == "--hash") o.hash = true;
    else if (flag == "--introspection") o.introspection = true;
    else if (flag == "--converge") o.converge = true;
    else if (flag == "--controller") {
      const std::string c = value();
      if (c != "target" && !isControllerKind(c))
        usageError("--controller: expected paper, target, orca, social_force, bug2 or potential_field, got '" + c + "'");
      o.controller = c;
    }
    else if (flag == "--safety") {
      const std::string v = value();
      if (v != "on" && v != "off") usageError("--safety: expected on or off, got '" + v + "'");
      o.safety = v == "on";
    }
    else if (flag == "--model") setModel(o, value());
    else if (flag == "--json") o.json = true;
    else usageError("unknown flag '" + flag + "'");
  }
  if (o.float32 && o.record == 0) usageError("--float32 needs --record K");
  return o;
}

/// splitmix64: a tiny, portable, seeded generator (the scene must not depend on the C++ library).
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
  std::vector<Vec2> starts;
  std::vector<ObstacleDef> boxes;
  Vec2 target;
};

constexpr double kRobotRadius = 0.25;
constexpr double kMaxSpeed = 2.0;
constexpr double kVision = 4.0;
constexpr double kDt = 0.03;
constexpr double kJitter = 0.3;
constexpr double kBoxSize = 2.0;
constexpr double kStartClearance = 0.5;

/// Distance from p to a square box of side kBoxSize centred on c with axis ax (negative inside).
double boxDistance(const Vec2& p, const Vec2& c, const Vec2& ax) {
  const Vec2 d = p - c;
  const double lx = std::abs(d.dot(ax)) - kBoxSize / 2, ly = std::abs(cross(ax, d)) - kBoxSize / 2;
  const double outside = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
  return outside > 0 ? outside : std::max(lx, ly);
}

/// Boxes first, over the field; then robots fill the grid sites row by row (jittered), skipping
/// every site that would start closer than kStartClearance to a box, until N robots stand.
/// So the crowd starts among the obstacles, at the density asked for, not in a cleared patch.
Scene standardScene(const Options& o) {
  const long cols = static_cast<long>(std::ceil(std::sqrt(static_cast<double>(o.robots))));
  const double width = (cols - 1) * o.spacing;
  const double ahead = o.ahead >= 0 ? o.ahead : (o.steps + o.warmup) * kDt * kMaxSpeed + 2 * kVision;
  // Rows needed grow with the sites lost to boxes; retry with more rows if the estimate was short.
  for (double extra = 1.3;; extra *= 1.25) {
    Scene s;
    Rng rng{o.seed};
    const long rows = static_cast<long>(std::ceil(extra * o.robots / cols)) + 1;
    const double height = (rows - 1) * o.spacing;
    const double x0 = -kVision, x1 = width + ahead, y0 = -kVision, y1 = height + kVision;
    const long count = std::lround(o.density * (x1 - x0) * (y1 - y0) / 100.0);
    // Boxes binned by 4 m cells, to test each site against the boxes near it only.
    const double cell = 4.0;
    const long gx = static_cast<long>(std::ceil((x1 - x0) / cell)) + 1;
    const long gy = static_cast<long>(std::ceil((y1 - y0) / cell)) + 1;
    std::vector<std::vector<int>> bins(static_cast<std::size_t>(gx * gy));
    std::vector<Vec2> centres, axes;
    for (long b = 0; b < count; ++b) {
      const Vec2 c(rng.uniform(x0, x1), rng.uniform(y0, y1));
      const double angle = rng.uniform(0.0, M_PI / 2);
      s.boxes.push_back(ObstacleDef::box(c, Vec2(kBoxSize, kBoxSize), angle));
      centres.push_back(c);
      axes.emplace_back(std::cos(angle), std::sin(angle));
      const long bx = static_cast<long>((c.x() - x0) / cell), by = static_cast<long>((c.y() - y0) / cell);
      bins[static_cast<std::size_t>(by * gx + bx)].push_back(static_cast<int>(b));
    }
    auto clearOfBoxes = [&](const Vec2& q) {
      const long bx = static_cast<long>((q.x() - x0) / cell), by = static_cast<long>((q.y() - y0) / cell);
      for (long y = std::max(0L, by - 1); y <= std::min(gy - 1, by + 1); ++y)
        for (long x = std::max(0L, bx - 1); x <= std::min(gx - 1, bx + 1); ++x)
          for (int b : bins[static_cast<std::size_t>(y * gx + x)])
            if (boxDistance(q, centres[b], axes[b]) < kRobotRadius + kStartClearance) return false;
      return true;
    };
    s.starts.reserve(o.robots);
    for (long site = 0; site < rows * cols && static_cast<long>(s.starts.size()) < o.robots; ++site) {
      const Vec2 q((site % cols) * o.spacing + rng.uniform(-kJitter, kJitter),
                   (site / cols) * o.spacing + rng.uniform(-kJitter, kJitter));
      if (clearOfBoxes(q)) s.starts.push_back(q);
    }
    if (static_cast<long>(s.starts.size()) < o.robots) continue;
    double top = 0.0;
    for (const Vec2& q : s.starts) top = std::max(top, q.y());
    s.target = o.converge ? Vec2(width / 2, top / 2) : Vec2(width + 1000.0, top / 2);
    return s;
  }
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) h = (h ^ p[k]) * 0x100000001B3ull;
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    const Scene scene = standardScene(o);
    WorldDef def;
    def.dt = kDt;
    def.threads = o.threads;
    def.record_every = o.record;
    def.robot_bodies = o.bodies;
    def.introspection = o.introspection;
    def.record_float32 = o.float32;
    def.seed = o.seed;  // the robot models' draws
    World world(def);
    for (const auto& box : scene.boxes) world.addObstacle(box);
    for (const Vec2& q : scene.starts) {
      RobotDef r;
      r.position = q;
      r.radius = kRobotRadius;
      r.max_speed = kMaxSpeed;
      r.vision_radius = kVision;
      r.rays = o.rays;
      r.target = scene.target;
      r.goal_radius = 2.0;
      r.sensing = o.sensing;
      r.actuation = o.actuation;
      r.kinematics = o.kinematics;
      world.addRobot(r);
    }
    world.checkStart();
    if (o.controller == "target") world.setController(std::make_shared<TargetController>());
    else if (o.controller == "paper") world.setController(std::make_shared<PaperController>());
    else world.setController(makeController(o.controller));
    SafetySettings safety;
    safety.enabled = o.safety;
    world.setSafety(safety);

    const std::uint64_t recording_estimate = world.recordingBytes(o.warmup + o.steps);
    using Clock = std::chrono::steady_clock;
    const auto w0 = Clock::now();
    world.step(o.warmup);
    const auto w1 = Clock::now();
    const PhaseTimes before = world.phaseTimes();
    // Timed steps in up to 10 slices, sampling what the robots see after each one.
    double wall = 0.0, cpu = 0.0, neighbours = 0.0, hits = 0.0;
    int samples = 0;
    const long slices = std::min<long>(10, o.steps);
    long done = 0;
    for (long k = 0; k < slices; ++k) {
      const long n = (o.steps * (k + 1)) / slices - done;
      const auto t0 = Clock::now();
      const double c0 = processCpuSeconds();
      world.step(n);
      cpu += processCpuSeconds() - c0;
      wall += std::chrono::duration<double>(Clock::now() - t0).count();
      done += n;
      neighbours += world.meanNeighbours();
      hits += world.meanRayHits();
      ++samples;
    }
    const PhaseTimes after = world.phaseTimes();
    const double sense = after.sense - before.sense, decide = after.decide - before.decide;
    const double commit = after.commit - before.commit, monitor = after.monitor - before.monitor;
    const double phases = std::max(sense + decide + commit + monitor, 1e-300);
    const double rate = static_cast<double>(o.robots) * o.steps / wall;
    const double ms = 1e3 * wall / o.steps;
    const double setup = std::chrono::duration<double>(w1 - w0).count();

    std::uint64_t state_hash = 0xcbf29ce484222325ull, traj_hash = 0xcbf29ce484222325ull;
    if (o.hash) {
      state_hash = fnv(state_hash, world.positions(), sizeof(double) * 2 * o.robots);
      state_hash = fnv(state_hash, world.velocities(), sizeof(double) * 2 * o.robots);
      const auto& f = world.framePositions();
      traj_hash = fnv(traj_hash, f.data(), f.size() * sizeof(double));
      const auto& f32 = world.framePositionsF32();
      traj_hash = fnv(traj_hash, f32.data(), f32.size() * sizeof(float));
      traj_hash = fnv(traj_hash, world.frameEvents().data(), world.frameEvents().size());
      for (const auto* v : {&world.frameWeights(), &world.frameTerms(), &world.frameForces()})
        traj_hash = fnv(traj_hash, v->data(), v->size() * sizeof(float));
      traj_hash = fnv(traj_hash, world.frameTimes().data(), world.frameTimes().size() * sizeof(double));
      traj_hash = fnv(traj_hash, world.frameVelocities().data(), world.frameVelocities().size() * sizeof(double));
      // Everything else the run decided: outcome, arrivals, collision log, robot memories.
      const Outcome& oc = world.outcome();
      for (double v : {oc.min_clearance_robot_robot, oc.min_clearance_robot_obstacle}) state_hash = fnv(state_hash, &v, 8);
      for (int v : {oc.arrived, oc.robot_robot_collisions, oc.robot_obstacle_collisions}) state_hash = fnv(state_hash, &v, 4);
      const auto& arr = world.arrivalSteps();
      state_hash = fnv(state_hash, arr.data(), arr.size() * sizeof(arr[0]));
      for (const CollisionEvent& c : world.collisions()) {
        state_hash = fnv(state_hash, &c.step, 8);
        const int v[3] = {c.with_obstacle ? 1 : 0, c.a, c.b};
        state_hash = fnv(state_hash, v, sizeof v);
      }
      // The memories as the paper's fields (a kind that keeps only a clock: the paper memory's
      // start values and its clock, as when every kind shared the paper's memory type).
      std::vector<PaperMemory> memories;
      if (o.controller == "paper") {
        memories = world.memoriesOf<PaperMemory>();
      } else if (const ControllerMemory* cm = world.controllerMemory()) {
        for (int i = 0; i < cm->size(); ++i)
          for (const MemoryField& f : cm->fields(i))
            if (f.name == "time") memories.emplace_back().time = f.value;
      }
      for (const PaperMemory& m : memories) {
        const double d[8] = {m.since_obstacle, m.average_speed, m.best_goal_distance, m.since_progress,
                             m.trap_goal_distance, m.trapped_time, m.time, static_cast<double>(m.avoid_side)};
        const int b[2] = {m.trapped ? 1 : 0, m.arrived ? 1 : 0};
        state_hash = fnv(state_hash, d, sizeof d);
        state_hash = fnv(state_hash, b, sizeof b);
      }
    }
    const Outcome& out = world.outcome();
    if (o.json) {
      std::printf(
          "{\"controller\": \"%s\", \"safety\": %s, \"robots\": %ld, \"steps\": %ld, \"warmup\": %ld, \"threads\": %d, \"rays\": %d, \"spacing\": %g, "
          "\"obstacle_density\": %g, \"obstacles\": %d, \"seed\": %llu, \"robot_bodies\": %s, \"record\": %d, "
          "\"wall_seconds\": %.6f, \"warmup_seconds\": %.6f, \"robot_steps_per_second\": %.6g, \"ms_per_step\": %.6g, "
          "\"ns_per_robot_step\": %.6g, \"cpu_seconds\": %.6f, \"robot_steps_per_cpu_second\": %.6g, "
          "\"phase_shares\": {\"sense\": %.4f, \"decide\": %.4f, \"commit\": %.4f, \"monitor\": %.4f}, "
          "\"neighbours_per_robot\": %.4f, \"ray_hits_per_robot\": %.4f, \"collisions\": {\"robot_robot\": %d, "
          "\"robot_obstacle\": %d}, \"recording_bytes_estimate\": %llu, \"recorded_bytes\": %llu",
          o.controller.c_str(), o.safety ? "true" : "false", o.robots, o.steps, o.warmup, world.threadCount(), o.rays, o.spacing, o.density, world.obstacleCount(),
          static_cast<unsigned long long>(o.seed), o.bodies ? "true" : "false", o.record, wall, setup, rate, ms,
          1e9 / rate, cpu, static_cast<double>(o.robots) * o.steps / cpu, sense / phases, decide / phases, commit / phases, monitor / phases, neighbours / samples,
          hits / samples, out.robot_robot_collisions, out.robot_obstacle_collisions,
          static_cast<unsigned long long>(recording_estimate),
          static_cast<unsigned long long>(world.recordedBytes()));
      std::printf(", \"models\": [");
      for (std::size_t k = 0; k < o.models.size(); ++k) std::printf("%s\"%s\"", k ? ", " : "", o.models[k].c_str());
      std::printf("]");
      if (o.hash)
        std::printf(", \"state_hash\": \"%016llx\", \"trajectory_hash\": \"%016llx\"",
                    static_cast<unsigned long long>(state_hash), static_cast<unsigned long long>(traj_hash));
      std::printf("}\n");
    } else {
      std::printf("swarm_bench: controller %s (safety %s), %ld robots, %d obstacles, %d rays, %d thread(s), robot bodies %s\n",
                  o.controller.c_str(), o.safety ? "on" : "off", o.robots, world.obstacleCount(), o.rays, world.threadCount(), o.bodies ? "on" : "off");
      for (const auto& m : o.models) std::printf("  model                 %s\n", m.c_str());
      std::printf("  %ld timed steps after %ld warm-up steps (%.3f s): %.3f s\n", o.steps, o.warmup, setup, wall);
      std::printf("  robot-steps/s         %.4g  (%.1f ns per robot-step)\n", rate, 1e9 / rate);
      std::printf("  ms per step           %.4g\n", ms);
      std::printf("  CPU time              %.3f s (%.4g robot-steps per CPU second)\n", cpu,
                  static_cast<double>(o.robots) * o.steps / cpu);
      std::printf("  phases                sense %.1f %%  decide %.1f %%  commit %.1f %%  monitor %.1f %%\n",
                  100 * sense / phases, 100 * decide / phases, 100 * commit / phases, 100 * monitor / phases);
      std::printf("  per robot             %.2f neighbours, %.2f ray hits\n", neighbours / samples, hits / samples);
      std::printf("  collisions            %d robot-robot, %d robot-obstacle\n", out.robot_robot_collisions,
                  out.robot_obstacle_collisions);
      if (o.record > 0)
        std::printf("  recording             %.1f MB (recordingBytes said %.1f MB before the run)\n",
                    world.recordedBytes() / 1e6, recording_estimate / 1e6);
      if (o.hash)
        std::printf("  hash                  state %016llx  trajectory %016llx\n",
                    static_cast<unsigned long long>(state_hash), static_cast<unsigned long long>(traj_hash));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
