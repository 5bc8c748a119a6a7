#pragma once
/// @file priority.hpp
/// The event-driven priority system (paper 2.5, SPEC 4.5): which event holds for a robot, and how
/// its own memory (arrival, speed average, progress, trap state) evolves. Pure functions.
#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/paper_memory.hpp"

namespace swarmnav {

/// What the event table looks at, all from the robot's own perception and memory.
struct EventInputs {
  bool arrived = false;
  bool trapped = false;
  bool near_goal = false;
  double nearest_obstacle = 1e300;  ///< nearest ray hit, m
  double nearest_neighbour_gap = 1e300;  ///< nearest neighbour's centre distance minus two own radii, m
  int neighbours = 0;
};

/// The first event of the table (in precedence order) whose condition holds.
Event selectEvent(const EventInputs& in, const ControllerParams& params);

/// Advances a robot's memory by one step: own clock, speed average, arrival, progress towards the
/// goal, entering and leaving the trapped (escape) mode, and the remembered F_⊥ side.
/// @param nearest_obstacle nearest ray hit this step, m (1e300 when none)
void updateMemory(PaperMemory& memory, const Perception& perception, double nearest_obstacle,
                  const ControllerParams& params);

}  // namespace swarmnav
