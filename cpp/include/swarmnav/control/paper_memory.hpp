#pragma once
/// @file paper_memory.hpp
/// The paper controller's memory of one robot, kept across steps (local knowledge, SPEC section 3).
/// The world keeps one per robot and hands each decision only its own robot's (controller.hpp).
#include <vector>

#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/escape_plan.hpp"

namespace swarmnav {

struct PaperMemory {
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

  /// The fields introspection shows (Python's World.memory).
  std::vector<MemoryField> fields() const {
    return {{"avoid_side", double(avoid_side), MemoryField::Int},
            {"trapped", trapped ? 1.0 : 0.0, MemoryField::Bool},
            {"arrived", arrived ? 1.0 : 0.0, MemoryField::Bool},
            {"average_speed", average_speed, MemoryField::Float},
            {"since_progress", since_progress, MemoryField::Float}};
  }
};

}  // namespace swarmnav
