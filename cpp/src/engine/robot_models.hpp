#pragma once
/// @file robot_models.hpp
/// How real a robot is: its sensor model (noise, dropout, latency, field of view), its actuation
/// (velocity noise, acceleration limit, lag) and its kinematics (holonomic or unicycle). Every
/// default is off: a default robot senses the truth and moves exactly as commanded, as in the paper.
#include <cstdint>
#include <string>

namespace swarmnav {

/// Sensor model of one robot (scenario keys `sensing.*`). All σ are standard deviations.
struct SensingDef {
  double ray_noise = 0.0;           ///< absolute range σ, m
  double ray_noise_relative = 0.0;  ///< range σ per metre of range (σ = √(abs² + (rel·d)²))
  double ray_dropout = 0.0;         ///< probability that a ray's hit reads as no hit
  double ray_spurious = 0.0;        ///< probability that a ray reads a spurious short hit
  double neighbour_position_noise = 0.0;  ///< σ per axis of a neighbour's offset, m
  double neighbour_velocity_noise = 0.0;  ///< σ per axis of a neighbour's relative velocity, m/s
  double neighbour_miss = 0.0;            ///< probability that a visible neighbour is not seen this step
  int latency_steps = 0;                  ///< neighbours are seen where they were this many steps ago
  double field_of_view = 360.0;           ///< degrees, centred on the heading; 360 = all around
  double self_position_noise = 0.0;       ///< σ per axis of the robot's belief of its position, m
  double self_velocity_noise = 0.0;       ///< σ per axis of its belief of its velocity, m/s
  double odometry_drift = 0.0;            ///< random-walk σ of the position belief, m per √s
  bool rays_hit_robots = false;           ///< the ray ring sees other robots (their Box2D bodies)

  /// True when the model changes anything a robot perceives.
  bool any() const {
    return ray_noise > 0 || ray_noise_relative > 0 || ray_dropout > 0 || ray_spurious > 0 ||
           neighbour_position_noise > 0 || neighbour_velocity_noise > 0 || neighbour_miss > 0 ||
           latency_steps > 0 || field_of_view < 360.0 || self_position_noise > 0 || self_velocity_noise > 0 ||
           odometry_drift > 0 || rays_hit_robots;
  }
};

/// Actuation of one robot (scenario keys `actuation.*`).
struct ActuationDef {
  double velocity_noise = 0.0;    ///< σ per axis added to the velocity each step, m/s
  double max_acceleration = 0.0;  ///< limit of ‖Δv‖/dt, m/s²; 0 = none
  double lag = 0.0;               ///< first-order lag time constant, s; 0 = none
  bool any() const { return velocity_noise > 0 || max_acceleration > 0 || lag > 0; }
};

/// How a robot can move (scenario key `robot.kinematics`).
enum class Kinematics : int {
  Holonomic = 0,  ///< any velocity up to max_speed (the paper's robots)
  Unicycle = 1,   ///< differential drive: velocity along the heading only, turn rate limited
};

/// Kinematics and its limits.
struct KinematicsDef {
  Kinematics kind = Kinematics::Holonomic;
  double max_angular_speed = 6.0;  ///< unicycle turn-rate limit, rad/s
  double wheel_base = 0.0;         ///< distance between the wheels, m; > 0 also limits each wheel to max_speed
  /// Distance ahead of the centre of the point whose velocity the holonomic command sets
  /// (feedback linearisation); 0 = the robot's radius.
  double lookahead = 0.0;
};

}  // namespace swarmnav
