#pragma once
/// @file controller.hpp
/// The controller interface: one robot's perception and memory in, one force out.
#include <array>
#include <string>
#include <vector>

#include "swarmnav/control/escape_plan.hpp"
#include "swarmnav/control/bug.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// A robot's own memory, kept across steps (local knowledge, SPEC section 3).
/// The world owns one per robot and hands each controller call only its robot's.
struct RobotMemory {
  int avoid_side = 0;             ///< remembered side for F_⊥: +1 left, −1 right, 0 none yet
  double since_obstacle = 1e9;    ///< s since an obstacle was last in view
  double average_speed = 0.0;     ///< running average of own speed, m/s
  double best_goal_distance = 1e300;  ///< closest it has been to the target, m
  double since_progress = 0.0;    ///< s since best_goal_distance last improved enough
  bool trapped = false;           ///< in the trapped (escape) mode
  double trap_goal_distance = 0;  ///< goal distance when the trap was detected, m
  double trapped_time = 0.0;      ///< s since the escape last got closer to the goal
  double escape_best = 0.0;       ///< closest to the goal during the current escape, m
  bool arrived = false;           ///< has been within its goal radius
  double time = 0.0;              ///< own clock, s
  PlanMemory plan;                ///< own sensed map and the way out of traps
  BugMemory bug;                  ///< the bug2 kind's memory (m-line, hit point, mode)
};

/// Force terms of eq. 1, in this order, for introspection.
enum class Term : int { Target = 0, Group = 1, Obstacle = 2, Damping = 3 };
constexpr int kTermCount = 4;

/// Everything one controller call decided: the force and why.
struct Decision {
  Vec2 force{0.0, 0.0};                      ///< u_i, m/s² (unit mass)
  /// u_target, u_group, u_obstacle, u_damping (unweighted); Eigen does not zero itself, so say it.
  std::array<Vec2, kTermCount> terms{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
  std::array<double, kTermCount> weights{};  ///< α, β, γ, δ
  int event = 0;                             ///< index into Controller::eventNames()
  int clusters = 0;                          ///< virtual obstacles after clustering
};

/// A navigation controller. Implementations must be pure functions of (perception, memory):
/// decide() is called concurrently for different robots and must not touch shared state.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Computes robot's force from its perception; may update its own memory.
  virtual Decision decide(const Perception& perception, RobotMemory& memory) const = 0;
  /// Names of the events that Decision::event indexes.
  virtual std::vector<std::string> eventNames() const = 0;
};

}  // namespace swarmnav
