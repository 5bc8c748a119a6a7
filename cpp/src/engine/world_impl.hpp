#pragma once
// The world's state, shared by the files of the engine room that run the step's phases:
// world.cpp (lifecycle, the step), sensing.cpp, monitor.cpp, recorder.cpp. Private to engine/.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/actuation.hpp"
#include "engine/sensor_model.hpp"
#include "engine/shapes.hpp"
#include "engine/state_history.hpp"
#include "engine/thread_pool.hpp"
#include "engine/world.hpp"
#include "spatial/neighbour_grid.hpp"
#include "spatial/obstacle_world.hpp"
#include "spatial/robot_bodies.hpp"
#include "swarmnav/control/safety.hpp"
#include "swarmnav/control/target_controller.hpp"

namespace swarmnav {
namespace {

using Clock = std::chrono::steady_clock;

inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

inline std::int64_t nanos(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
}

inline bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

/// A number as printf's %g writes it (6 significant digits), for messages.
inline std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string str(const Vec2& p) {
  std::ostringstream s;
  s.precision(4);
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

/// Robots sensed, then decided, then integrated as one block inside a parallel chunk: small enough
/// that the block's perception records are still in cache when its controllers read them.
constexpr std::int64_t kBlock = 64;

/// Longest sensing latency, steps: the history holds this many past states of every robot.
constexpr int kMaxLatencySteps = 10000;

}  // namespace

/// What robot r's own sensing and actuation errors may hide, m (the safety layer's allowance:
/// docs/controller.md, "The safety layer").
double sensingMargin(const RobotDef& r, double dt);

/// Refuses robot-model values out of range, naming the key (robot_models.cpp).
void checkRobotModels(const RobotDef& r, const WorldDef& def, int index);  // throws EngineError

struct World::Impl {
  /// Per-robot monitoring state: the overlaps seen after the previous step.
  struct OverlapState {
    std::vector<int> robots;     // partners j > i currently overlapping
    std::vector<int> obstacles;  // obstacle indices currently overlapping
  };

  /// Scratch of one parallel chunk.
  struct Scratch {
    std::vector<int> near, now;
    ObstacleWorld::Around around;
    std::vector<ObstacleWorld::Around> block_around;  // a block's, from its monitor to its sensing
    std::vector<const NeighbourGrid::Slot*> candidate_slots;
    std::vector<NeighbourReading> candidates;
    std::vector<int> candidate_index;
    std::vector<std::size_t> order;
    std::vector<std::uint64_t> ids;
    std::vector<ObstacleReading> rays;
    std::vector<double> ray_fraction;
    std::vector<float> robot_fraction;
    SafetyScratch safety;
  };

  /// This thread's scratch, kept across steps (its buffers stay allocated: no allocation per step).
  /// Only ever used by one chunk at a time on its thread; it holds nothing between uses.
  static Scratch& threadScratch();

  WorldDef def;
  std::vector<RobotDef> robots;
  std::vector<double> pos, vel;            // row-major N×2: the state now
  std::vector<double> pos_back, vel_back;  // the other buffer: after a step, the state it sensed
  std::vector<double> radius;              // body radii, for the grid
  std::vector<ObstacleDef> obstacles;
  std::vector<ObstaclePiece> pieces;
  ObstacleWorld obstacle_world;
  std::shared_ptr<const Controller> controller = std::make_shared<TargetController>();
  std::shared_ptr<BatchController> batch;  // when set: one decideAll per step instead of decideRobot
  std::vector<Perception> batch_perceptions;
  SafetySettings safety;                // the safety layer, after every decision (control/safety.hpp)
  std::vector<double> sensing_margin;   // per robot: what its sensing errors may hide, m (startModels)
  std::vector<Vec2> batch_forces;
  ThreadPool pool;

  RobotBodies bodies;  // the robots' Box2D mirror (kinematic bodies), when WorldDef::robot_bodies

  // Robot models (robot_models.hpp): what each robot perceives and how it moves, when not the truth.
  struct Motion {
    double heading = 0.0;  // rad
    Vec2 drift{0.0, 0.0};  // odometry drift of its position belief, m
  };
  std::vector<Motion> motion, motion_back;  // swapped with the state in commit
  std::vector<std::uint64_t> identity;      // key of each robot's draws
  std::vector<char> models_on;              // robot's SensingDef changes its perception
  std::vector<OwnBelief> belief;            // what it believed about itself in the last sense
  std::vector<std::vector<int>> neighbour_index;  // index of each sensed neighbour (models on)
  StateHistory history;                     // past states, for latency
  bool track_headings = false, record_headings = false;
  bool motion_moves = false;  // some robot's heading or drift changes: the motion buffers swap
  std::vector<double> frame_heading;

  // Sense buffers, one per robot, reused every step (capacity stays allocated).
  // (pos_back/vel_back and these hold the last step's perception after a commit: perceptionOf.)
  std::vector<std::vector<NeighbourReading>> neighbours;
  std::vector<std::vector<ObstacleReading>> readings;
  std::map<int, std::vector<Vec2>> ray_tables;  // ray count → unit directions
  std::vector<const std::vector<Vec2>*> ray_table_of;
  std::unique_ptr<ControllerMemory> memory;  // the robots' memories, made by the controller at the start
  std::vector<TermInfo> terms;               // the controller's term table (recording, NaN guard)
  std::vector<Decision> decisions;
  NeighbourGrid grid;
  double cell = 1.0;
  bool sensed = false;  // the sense buffers hold what the last step sensed (else: on demand)
  bool fresh = false;   // senseAll filled the sense buffers from the current state: the step reuses them

  // Monitoring. The monitor of a step runs fused into the next step's loop (it reads the same
  // snapshot that step senses), or on its own when step() returns.
  struct BlockSummary {
    double rr = 1e300, ro = 1e300;  // smallest clearances in the block
    int arrived = 0;                // robots of the block arrived so far
    bool events = false;            // some robot of the block has collision onsets
    bool monitored = false;
  };
  std::vector<BlockSummary> blocks;
  std::int64_t block = kBlock;  // robots per block: smaller for small crowds (start())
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
  /// `near`, when given, is obstacle_world.around(q(i), vision radius) of this very state.
  void senseRobot(int i, Scratch& s, const ObstacleWorld::Around* near = nullptr);
  void senseTruth(int i, Scratch& s, const ObstacleWorld::Around* near);
  void castRays(int i, Scratch& s, const ObstacleWorld::Around& near);
  void applySensorModel(int i, Scratch& s);  // the sensor-model seam
  void startModels();
  void decideRobot(int i, Scratch& s);
  /// The safety layer over robot i's decision (its force replaced when its command is unsafe).
  void applySafety(int i, const Perception& pc, Scratch& s);
  void decideBatch();  // the batch controller's call, then its forces as the decisions
  void integrateRobot(int i, Scratch& s);
  /// A unicycle's velocity after its step, its forward speed held within what the safety lines permit.
  Vec2 safeAlongHeading(int i, const UnicycleCommand& c, const UnicycleStep& st, Scratch& s) const;
  /// With `near`, robot i's pieces within its vision radius are gathered into *near (what its
  /// sensing of the same state needs) and the obstacle clearance is read from them.
  void monitorRobot(int i, Scratch& s, ObstacleWorld::Around* near = nullptr);
  /// With `arounds`, robot lo + k's gather goes to (*arounds)[k] (the block's sensing reuses them).
  void monitorBlock(std::int64_t block_index, Scratch& s, std::vector<ObstacleWorld::Around>* arounds = nullptr);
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

}  // namespace swarmnav
