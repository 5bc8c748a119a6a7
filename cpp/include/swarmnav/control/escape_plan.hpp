#pragma once
/// @file escape_plan.hpp
/// The way out of traps: once a robot stops making progress it steers by its own sensed map
/// (SensedMap), towards a point on the shortest way to its goal with every unseen cell assumed
/// free (planning under the free-space assumption). What eq. 1's target term aims at changes;
/// eq. 1 does not.
#include <vector>

#include "swarmnav/control/sensed_map.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

struct ControllerParams;

/// A robot's planning memory: its map, whether it steers by it, and the current way.
struct PlanMemory {
  SensedMap map;
  bool planning = false;        ///< steering by the map (entered when progress stalls, kept until arrival)
  bool blocked = false;         ///< the known map leaves no way: fall back on wall following
  std::vector<Vec2> path;       ///< the current way, from where it was planned into the goal disc
  double planned_at = -1e300;   ///< own clock when the way was planned, s
  int planned_walls = -1;       ///< map.wallCells() when it was planned
  double path_length = 0.0;     ///< length of the way from the robot when planned, m
};

/// Records this step's ray hits in the map.
void recordHits(PlanMemory& memory, const Perception& perception);

/// The point the robot steers at this step: the goal itself while the straight line to it is open
/// in its map, otherwise the farthest point of its way within `lookahead` that it can go straight
/// to (the way replanned when new walls close it, every `replan_interval` or when the robot has
/// left it). Sets memory.blocked when the map leaves no way.
/// @param now own clock, s
Vec2 steerPoint(PlanMemory& memory, const Perception& perception, double now, const ControllerParams& params);

}  // namespace swarmnav
