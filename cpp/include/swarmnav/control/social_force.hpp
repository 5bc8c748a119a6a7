#pragma once
/// @file social_force.hpp
/// The social force model (Helbing & Molnár 1995; Helbing, Farkas & Vicsek 2000), per unit mass:
///   f_i = (v0·e_i − v_i)/τ + Σ_j f_ij + Σ_W f_iW
///   f_ij = [A·exp((r_ij − d_ij)/B) + k·g(r_ij − d_ij)]·n_ij + κ·g(r_ij − d_ij)·Δv^t_ji·t_ij
///   f_iW = [A_w·exp((r_i − d_iW)/B_w) + k·g(r_i − d_iW)]·n_iW − κ·g(r_i − d_iW)·(v_i·t_iW)·t_iW
/// with g(x) = max(x, 0), n_ij the unit vector from j to i, t_ij ⟂ n_ij, and an anisotropy
/// weight λ + (1 − λ)(1 + cos φ_ij)/2 on the exponential term (Helbing's later form; λ = 1 is HFV2000).
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Parameters of the social force model, per unit mass (HFV2000's per-80-kg values: A = 25,
/// B = 0.08, k = 1500, κ = 3000; the defaults below widen B for robots that must never touch).
struct SocialForceParams {
  double desired_speed = 2.0;   ///< v0, m/s (the engine clamps to the robot's max speed)
  double relaxation_time = 0.5; ///< τ, s
  double arrive_time = 1.0;     ///< the desired speed falls to distance/this near the target, s
  double robot_strength = 25.0; ///< A, m/s²
  double robot_range = 0.3;     ///< B, m
  double wall_strength = 25.0;  ///< A_w, m/s²
  double wall_range = 0.3;      ///< B_w, m
  double anisotropy = 0.5;      ///< λ in [0, 1]: weight of what is behind the robot
  bool body_force = false;      ///< add the contact terms k·g and κ·g (they act only on overlap)
  double body_stiffness = 1500.0;   ///< k, 1/s²
  double friction_stiffness = 3000.0;  ///< κ, 1/(m·s)
};

/// The parts of f_i, for introspection.
struct SocialForceTerms {
  Vec2 driving{0.0, 0.0};  ///< (v0·e − v)/τ
  Vec2 robots{0.0, 0.0};   ///< Σ_j f_ij
  Vec2 walls{0.0, 0.0};    ///< Σ_W f_iW
};

/// f_ij of one neighbour on robot i (offset = q_j − q_i, relative_velocity = v_j − v_i),
/// `heading` the unit direction robot i wants to go (for the anisotropy; zero: isotropic).
Vec2 socialRobotForce(const Vec2& offset, const Vec2& relative_velocity, double combined_radius,
                      const Vec2& heading, const SocialForceParams& p);
/// f_iW of one wall point at `offset` (robot centre to the nearest surface point).
Vec2 socialWallForce(const Vec2& offset, const Vec2& velocity, double radius, const SocialForceParams& p);
/// The desired velocity: v0 towards the target, slowing to stop on it.
Vec2 socialDesiredVelocity(const Vec2& position, const Vec2& target, const SocialForceParams& p);

/// f_i for one robot from its perception: each neighbour (assumed of the robot's own radius) and
/// the nearest hit of each obstacle the ray ring sees. `walls` is reused storage.
SocialForceTerms socialForce(const Perception& perception, const SocialForceParams& p,
                             std::vector<ObstacleReading>& walls);

}  // namespace swarmnav
