#include "swarmnav/control/priority.hpp"

#include <algorithm>

#include "swarmnav/control/obstacle_behaviour.hpp"

namespace swarmnav {

Event selectEvent(const EventInputs& in, const ControllerParams& params) {
  if (in.nearest_neighbour_gap < params.too_close_gap) return Event::TooClose;
  if (in.arrived) return Event::Arrived;
  if (in.trapped) return Event::Trapped;
  if (in.near_goal) return Event::NearGoal;
  if (in.nearest_obstacle < params.obstacle_near_distance) return Event::ObstacleNear;
  if (in.neighbours >= params.crowded_neighbours) return Event::Crowded;
  if (in.neighbours == 0) return Event::Alone;
  return Event::Free;
}

void updateMemory(PaperMemory& m, const Perception& p, double nearest_obstacle, const ControllerParams& params) {
  const double dt = p.dt;
  m.time += dt;
  m.average_speed += (p.velocity.norm() - m.average_speed) * std::min(1.0, dt / params.speed_average_time);

  const Vec2 to_goal = p.target - p.position;
  const double goal_distance = to_goal.norm();
  if (goal_distance <= p.goal_radius) m.arrived = true;

  const bool sees_obstacle = nearest_obstacle < 1e299;
  m.since_obstacle = sees_obstacle ? 0.0 : m.since_obstacle + dt;

  // Progress: the trap timer restarts whenever the robot gets trap_progress closer than ever before.
  if (goal_distance < m.best_goal_distance - params.trap_progress) {
    m.best_goal_distance = goal_distance;
    m.since_progress = 0.0;
  } else {
    m.since_progress += dt;
  }

  if (params.use_sensed_map) {
    // Trapped is no progress towards the goal for trap_time (stopped, dithering or circling alike):
    // from then on the robot steers by its own map, until it arrives.
    const bool slow = m.time > params.speed_average_time && m.average_speed < params.trap_speed;
    if (!m.arrived && (m.since_progress > params.trap_time || slow)) m.plan.planning = true;
    if (m.arrived) m.plan.planning = false;
    if (m.since_obstacle > params.side_memory_time) m.avoid_side = 0;
    if (sees_obstacle && m.avoid_side == 0 && goal_distance > 0) m.avoid_side = chooseSide(p, to_goal / goal_distance);
    return;
  }

  const bool near_goal = goal_distance <= p.goal_radius + params.near_goal_margin;
  if (m.trapped) {
    // The flip timer runs only while the escape makes no headway towards the goal.
    if (goal_distance < m.escape_best - params.trap_progress) {
      m.escape_best = goal_distance;
      m.trapped_time = 0.0;
    } else {
      m.trapped_time += dt;
    }
    // Leave the wall once clearly closer than where the trap began, or (as in Bug2) once no
    // farther and the way to the target is open.
    const bool escaped = goal_distance < m.trap_goal_distance - params.escape_progress ||
                         (goal_distance <= m.trap_goal_distance && goal_distance > 0 &&
                          directionFree(p, to_goal / goal_distance, params.trap_obstacle_distance));
    const bool lost_wall = m.since_obstacle > params.side_memory_time;
    if (escaped || lost_wall || m.arrived) {
      m.trapped = false;
      m.since_progress = 0.0;
      m.best_goal_distance = goal_distance;
    } else if (m.trapped_time > params.escape_timeout) {
      m.avoid_side = -m.avoid_side;  // this way round did not work: try the other
      m.trapped_time = 0.0;
    }
  } else if (!m.arrived && !near_goal && nearest_obstacle < params.trap_obstacle_distance && goal_distance > 0 &&
             !directionFree(p, to_goal / goal_distance, params.trap_obstacle_distance)) {
    // Stalled with an obstacle across the way to the target (a crowd alone is no trap).
    const bool stalled = m.since_progress > params.trap_time;
    const bool slow = m.time > params.speed_average_time && m.average_speed < params.trap_speed;
    if (stalled || slow) {
      m.trapped = true;
      m.trap_goal_distance = goal_distance;
      m.escape_best = goal_distance;
      m.trapped_time = 0.0;
    }
  }

  // The F_⊥ side: chosen when obstacles come into view, kept while they stay (and during an escape).
  if (!m.trapped && m.since_obstacle > params.side_memory_time) m.avoid_side = 0;
  if (sees_obstacle && m.avoid_side == 0 && goal_distance > 0)
    m.avoid_side = chooseSide(p, to_goal / goal_distance);
}

}  // namespace swarmnav
