#pragma once
/// @file bug.hpp
/// Bug2 (Lumelsky & Stepanov 1987) for a holonomic robot with a ray ring, plus a short-range
/// robot–robot repulsion and a wall guard: go straight along the m-line (start → target) until an obstacle blocks
/// the way (the hit point), then follow the obstacle's boundary on a fixed side until the robot is
/// back on the m-line closer to the target than at the hit point and the way to the target is
/// free (the leave rule), then go straight again.
#include <vector>

#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Parameters of the Bug2 navigator.
struct BugParams {
  double speed = 2.0;             ///< cruise speed, m/s (the engine clamps to the robot's max)
  double relaxation_time = 0.3;   ///< τ of the velocity tracking, s
  double arrive_time = 1.0;       ///< near the target the speed falls to distance/this, s
  double hit_distance = 0.8;      ///< an obstacle this close (free travel) on the way starts following, m
  double follow_distance = 0.6;   ///< surface gap kept while following, m
  double follow_gain = 2.0;       ///< sideways correction per metre of gap error, 1/m
  int follow_side = 1;            ///< +1: turn left at a hit (obstacle on the right), −1: turn right
  double mline_tolerance = 0.3;   ///< on the m-line when closer to it than this, m
  double leave_margin = 0.5;      ///< leave only this much closer to the target than at the hit point, m
  double repulsion_strength = 20.0;  ///< robot–robot repulsion A·exp((2r − d)/B), m/s²
  double repulsion_range = 0.3;     ///< B, m
};

/// Bug2's own memory (kept across steps by the robot itself).
struct BugMemory {
  bool started = false;         ///< the m-line is fixed at the first step
  Vec2 mline_start{0.0, 0.0};   ///< where the robot started, m
  bool following = false;       ///< following a boundary (else going to the goal)
  Vec2 hit_point{0.0, 0.0};     ///< where the current boundary following began, m
  double hit_goal_distance = 0; ///< distance to the target at the hit point, m
  int mline_side = 0;           ///< side of the m-line last step (−1, 0, +1) while following
};

/// The bug2 kind's memory of one robot: Bug2's own and a clock.
struct Bug2Memory {
  BugMemory bug;
  double time = 0.0;  ///< own clock, s
  std::vector<MemoryField> fields() const {
    return {{"following", bug.following ? 1.0 : 0.0, MemoryField::Bool},
            {"hit_goal_distance", bug.hit_goal_distance, MemoryField::Float},
            {"time", time, MemoryField::Float}};
  }
};

/// Bug2's leave rule: while following, leave when the robot is on the m-line (within the
/// tolerance, or crossed it since the last step), at least leave_margin closer to the target than
/// at the hit point, and the way to the target is free.
/// @param side_now   side of the m-line now (sign of cross(target − start, q − start))
/// @param side_before side of the m-line at the previous step
bool bugShouldLeave(const Vec2& position, const Vec2& target, const BugMemory& memory, int side_now,
                    int side_before, bool way_free, const BugParams& p);

/// Distance of `position` from the m-line segment start → target, m.
double bugMlineDistance(const Vec2& position, const Vec2& start, const Vec2& target);

/// The velocity that follows the boundary through the nearest hit `hit` (offset from the robot):
/// along the tangent on the follow side, corrected towards the follow gap.
Vec2 bugFollowVelocity(const Vec2& hit, double radius, const BugParams& p);

/// The wall guard: the force with any part removed that would, within this step, close more than
/// half the remaining gap (less 2 cm) to a ray hit. The robot repulsion cannot push a robot into a wall.
Vec2 bugWallGuard(const Perception& perception, Vec2 force);

/// What one Bug2 call decided.
struct BugOutcome {
  Vec2 force{0.0, 0.0};      ///< m/s²
  Vec2 tracking{0.0, 0.0};   ///< (v_desired − v)/τ
  Vec2 repulsion{0.0, 0.0};  ///< Σ robot–robot repulsion
  bool following = false;
  bool left_boundary = false;  ///< the leave rule fired in this step
};

/// One step of Bug2 for one robot, from its perception and its memory.
BugOutcome bugStep(const Perception& perception, BugMemory& memory, const BugParams& p);

}  // namespace swarmnav
