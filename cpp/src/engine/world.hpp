#pragma once
/// @file world.hpp
/// The simulated world: robots, static obstacles, and the synchronous sense–decide–commit step.
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/errors.hpp"
#include "engine/robot_models.hpp"
#include "engine/shapes.hpp"
#include "swarmnav/control/batch_controller.hpp"
#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/safety.hpp"
#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// World-wide settings.
struct WorldDef {
  double dt = 0.03;          ///< step length, s (> 0)
  int threads = 0;           ///< worker threads for sense and decide; 0 = all cores
  int record_every = 1;      ///< keep positions every k-th step; 0 = no trajectory
  bool record_velocities = true;  ///< also keep velocities in the trajectory
  /// Keep the trajectory as float32 (framePositionsF32/frameVelocitiesF32, half the memory;
  /// float32 resolves about 0.1 mm at 1 km) instead of float64 (framePositions/frameVelocities).
  bool record_float32 = false;
  bool introspection = false;     ///< record event, α β γ δ and terms per robot and frame
  bool line_of_sight = true;      ///< obstacles block robot–robot vision
  bool robot_bodies = true;       ///< mirror robots as Box2D kinematic bodies (see docs)
  std::uint64_t seed = 0;         ///< key of every random draw of the sensor and actuation models
};

/// Definition of one robot. The world copies it.
struct RobotDef {
  Vec2 position{0.0, 0.0};  ///< m
  Vec2 velocity{0.0, 0.0};  ///< m/s
  double radius = 0.25;     ///< body radius, m
  double max_speed = 2.0;   ///< m/s
  double vision_radius = 4.0;  ///< m
  int rays = 32;            ///< range rays in the ring (≥ 3)
  int group = 0;            ///< group index
  Vec2 target{0.0, 0.0};    ///< the group's target, m
  double goal_radius = 2.0; ///< m
  SensingDef sensing;        ///< how it senses (default: the truth)
  ActuationDef actuation;    ///< how its velocity follows the force (default: exactly)
  KinematicsDef kinematics;  ///< holonomic (default) or unicycle
  /// Key of its random draws; −1: its index. Give each robot the same identity whatever order
  /// robots are created in, and the run does not depend on that order.
  std::int64_t identity = -1;
};

/// The onset of an overlap (SPEC section 5).
struct CollisionEvent {
  std::int64_t step = 0;  ///< step after which the overlap was first seen
  bool with_obstacle = false;
  int a = 0;  ///< robot index
  int b = 0;  ///< other robot index, or obstacle index when with_obstacle
};

/// Outcome counters accumulated over the run.
struct Outcome {
  std::int64_t steps = 0;
  int arrived = 0;
  int robot_robot_collisions = 0;
  int robot_obstacle_collisions = 0;
  double min_clearance_robot_robot = 1e300;     ///< smallest surface gap seen, m (1e300: none in range)
  double min_clearance_robot_obstacle = 1e300;  ///< m
};

/// Wall-clock time spent in each phase since the world was made, s. Sense and decide run fused in
/// one parallel loop (each robot is decided right after it is sensed); that loop's wall time is
/// split between them in proportion to the thread time each took. Commit includes the Box2D robot
/// mirror; monitor includes the neighbour-grid rebuild and the recording.
struct PhaseTimes {
  double sense = 0.0, decide = 0.0, commit = 0.0, monitor = 0.0;
};

/// The world. Robots and obstacles are added before the first step; after that the layout is fixed.
/// Index-based: robots and obstacles are named by the index their add call returned.
class World {
 public:
  /// @throws std::invalid_argument when a setting is out of range.
  explicit World(const WorldDef& def = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds a static obstacle. @throws std::invalid_argument naming the obstacle and the reason.
  int addObstacle(const ObstacleDef& def);
  /// Adds a robot. @throws std::invalid_argument naming the robot and the reason.
  int addRobot(const RobotDef& def);
  /// Sets the controller every robot runs (shared, must be thread-safe). Default: target only.
  void setController(std::shared_ptr<const Controller> controller);
  /// Sets a controller that decides for all robots at once, once per step (replaces the per-robot
  /// one; nullptr goes back to it). Its event is always 0, named "batch", and it has no terms.
  void setBatchController(std::shared_ptr<BatchController> controller);
  /// Turns the safety layer on or off for every robot, whatever decides their forces (default: off;
  /// the scenario's `controller.safety`). @throws EngineError for a margin out of 0..4 radii.
  void setSafety(const SafetySettings& settings);
  const SafetySettings& safety() const;
  /// Checks that robots start apart from each other and from obstacles: the first robot (in the
  /// order added) that overlaps an obstacle or an earlier robot is at fault; of what it overlaps,
  /// the obstacle (the first one) counts before the robot (the earliest one).
  /// @throws EngineError("robot", that robot, "position", ..., other "obstacle" or "robot" and its index).
  void checkStart() const;
  /// Fixes the layout now, as the first step would: afterwards no robot or obstacle can be added,
  /// so positions() and velocities() keep their address for the world's lifetime.
  void freeze();
  /// True once the layout is fixed (by freeze() or the first step).
  bool frozen() const;

  /// Runs up to n steps; before each step calls keep_going (if given) and stops when it returns false.
  /// @return the number of steps run. @throws std::runtime_error when a force or state turns non-finite.
  std::int64_t step(std::int64_t n, const std::function<bool()>& keep_going = {});

  int robotCount() const;
  int obstacleCount() const;
  int threadCount() const;
  double dt() const;
  double time() const;
  std::int64_t stepCount() const;
  /// Positions, row-major N×2, m. Valid until the next addRobot.
  const double* positions() const;
  /// Velocities, row-major N×2, m/s.
  const double* velocities() const;
  /// Headings, rad (N): a unicycle's orientation; a holonomic robot's last direction of motion
  /// (at the start: towards its target). Kept when some robot needs them (unicycle or a field of view).
  std::vector<double> headings() const;
  /// Step at which each robot first arrived, −1 if not yet (empty before the first step).
  const std::vector<std::int64_t>& arrivalSteps() const;
  /// Every collision onset so far, in step and robot order.
  const std::vector<CollisionEvent>& collisions() const;
  const Outcome& outcome() const;
  const PhaseTimes& phaseTimes() const;
  const RobotDef& robot(int i) const;
  const ObstacleDef& obstacle(int i) const;
  /// The convex pieces obstacles were split into (walls are several).
  const std::vector<ObstaclePiece>& obstaclePieces() const;
  /// The robots' memories, of the controller's own memory type; null before the start.
  const ControllerMemory* controllerMemory() const;
  /// The robots' memories as the controller kind's memory type M (e.g. PaperMemory); empty before
  /// the start. @throws std::logic_error when the controller keeps another type.
  template <class M>
  const std::vector<M>& memoriesOf() const;
  /// The force terms the controller's decisions carry (the recording's term table), in order.
  std::vector<TermInfo> terms() const;
  /// Where the Box2D kinematic mirror holds the robots (float32, as Box2D stores them), N×2
  /// row-major; empty when robot_bodies is off or before the first step. For tests.
  std::vector<double> mirrorPositions() const;
  /// The perception record robot i received in the last step (built on demand for step 0).
  /// Its spans stay valid until the next step.
  Perception perceptionOf(int i);
  /// Senses every robot at the current state, as the next step will (in parallel), and returns the
  /// records in robot order; the next step reuses them instead of sensing again. Valid until the
  /// next step. For observers that need every robot's perception between steps (learning envs).
  const std::vector<Perception>& senseAll();
  /// Neighbour pairs (i < j) that see each other at the given positions (N×2 row-major).
  std::vector<std::pair<int, int>> sightPairs(const double* positions) const;
  /// Mean neighbours and ray hits per robot over the last step.
  double meanNeighbours() const;
  double meanRayHits() const;

  // Recording: frames of positions (and velocities) every record_every steps, frame 0 = start.
  // The recording grows frame by frame (nothing is reserved for the whole run up front);
  // recordingBytes says how much a run will need.
  std::int64_t frameCount() const;
  const std::vector<double>& framePositions() const;   ///< frames × N × 2 (empty with record_float32)
  const std::vector<double>& frameVelocities() const;  ///< frames × N × 2 (empty when off or float32)
  const std::vector<float>& framePositionsF32() const;   ///< frames × N × 2 with record_float32, else empty
  const std::vector<float>& frameVelocitiesF32() const;  ///< frames × N × 2 with record_float32 (and velocities)
  const std::vector<double>& frameTimes() const;       ///< frames
  /// Headings per frame, frames × N, rad; recorded when some robot is a unicycle, else empty.
  const std::vector<double>& frameHeadings() const;
  // Introspection, per frame and robot (empty unless WorldDef::introspection):
  const std::vector<std::uint8_t>& frameEvents() const;  ///< frames × N
  const std::vector<float>& frameWeights() const;        ///< frames × N × T (T = terms().size())
  const std::vector<float>& frameTerms() const;          ///< frames × N × T × 2 (unweighted terms)
  const std::vector<float>& frameForces() const;         ///< frames × N × 2 (u_i)
  /// Names of the controller's events.
  std::vector<std::string> eventNames() const;
  /// Bytes the recording will add over `steps` more steps (the start frame included when the
  /// world has not stepped yet), with the settings of WorldDef. 0 when record_every is 0.
  std::uint64_t recordingBytes(std::int64_t steps) const;
  /// Bytes the recording holds now.
  std::uint64_t recordedBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What one recorded frame holds, as World::record writes it: bytes per robot and bytes besides
/// the robots (the frame's time). Per robot: the position (and velocity) in float64 or float32, a
/// float64 heading when some robot is a unicycle, and with introspection the event (uint8), a
/// float32 weight and term (x, y) per entry of the term table, and the force (float32 x, y).
/// World::recordingBytes counts with it, and so does the loader before any world exists.
struct FrameBytes {
  std::uint64_t per_robot = 0, per_frame = 0;
};
FrameBytes recordingFrameBytes(bool float32, bool velocities, bool headings, bool introspection, std::size_t terms);

template <class M>
const std::vector<M>& World::memoriesOf() const {
  static const std::vector<M> none;
  const ControllerMemory* memory = controllerMemory();
  if (!memory) return none;
  const auto* typed = dynamic_cast<const MemoryVector<M>*>(memory);
  if (!typed) throw std::logic_error("memoriesOf: the controller keeps another memory type");
  return typed->slots;
}

}  // namespace swarmnav
