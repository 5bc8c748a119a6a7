#pragma once
/// @file perception.hpp
/// What one robot knows at the start of a step (SPEC section 3): the only input of a controller.
#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// A robot seen within the vision radius with a clear line of sight.
struct NeighbourReading {
  Vec2 offset{0.0, 0.0};             ///< q_j − q_i, m
  Vec2 relative_velocity{0.0, 0.0};  ///< p_j − p_i, m/s
  double distance = 0.0;   ///< ‖q_j − q_i‖, m
  double radius = 0.0;     ///< its body radius, m (0: not known; the safety layer then takes its own)
};

/// One range ray that hit an obstacle.
struct ObstacleReading {
  Vec2 offset{0.0, 0.0};  ///< from the robot centre to the hit point, m
  double distance = 0.0;  ///< ‖offset‖, m (centre to obstacle surface)
  int ray = 0;            ///< index of the ray in the ring (ray k points at angle 2πk/rays)
};

/// A robot's perception record: its own state, its goal, and its local sensing. Nothing else.
struct Perception {
  Vec2 position{0.0, 0.0};  ///< own position q_i, m
  Vec2 velocity{0.0, 0.0};  ///< own velocity p_i, m/s
  Vec2 target{0.0, 0.0};    ///< its group's target (the goal is known), m
  double goal_radius = 2.0;    ///< m
  double radius = 0.25;        ///< own body radius, m
  double max_speed = 2.0;      ///< m/s
  double vision_radius = 4.0;  ///< range of the rays and of neighbour sensing, m
  int rays = 32;               ///< rays in the ring
  double dt = 0.03;            ///< step length, s (robots know their own clock)
  // Its own body's limits and sensors, as a datasheet gives them (the safety layer brakes with them).
  double max_acceleration = 0.0;  ///< ‖Δv‖/dt limit, m/s²; 0 = none (stops at once)
  double lag = 0.0;               ///< first-order actuation lag, s; 0 = none
  double sensing_margin = 0.0;    ///< distance its own sensing errors may hide, m (from its noise levels)
  Span<NeighbourReading> neighbours;  ///< sorted canonically, independent of robot order
  Span<ObstacleReading> obstacles;    ///< in ray order
};

}  // namespace swarmnav
