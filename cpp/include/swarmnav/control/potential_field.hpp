#pragma once
/// @file potential_field.hpp
/// The classic artificial potential field (Khatib 1986), made fair for a group: a saturated
/// attraction to the target that switches off inside the goal, Khatib's repulsion from each
/// obstacle the rays see and from each neighbour, and damping.
///   u = k_a·sat((1 − s/‖e‖)·e, u_a) + Σ_o η_o(1/ρ − 1/ρ0)/ρ²·n̂_o + Σ_j η_r(1/ρ − 1/ρ0r)/ρ²·n̂_j − k_d·v
/// with e = q_target − q, s = stop_fraction·goal_radius (no attraction inside s), ρ the surface gap.
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Parameters of the fair potential field.
struct PotentialFieldParams {
  double attraction_gain = 1.0;      ///< k_a, 1/s²
  double attraction_max = 10.0;      ///< u_a, saturation of the attraction, m/s²
  double stop_fraction = 0.5;        ///< attraction off within this fraction of the goal radius
  double obstacle_gain = 0.5;        ///< η_o, m³/s²
  double obstacle_influence = 1.0;   ///< ρ0, surface gap beyond which an obstacle does not repel, m
  double robot_gain = 0.3;           ///< η_r, m³/s²
  double robot_influence = 0.8;      ///< ρ0r, surface gap beyond which a neighbour does not repel, m
  double damping = 1.5;              ///< k_d, 1/s
  double min_gap = 0.02;             ///< ρ is never taken below this (the repulsion stays finite), m
};

/// Khatib's repulsion magnitude η(1/ρ − 1/ρ0)/ρ² for a surface gap ρ (0 beyond ρ0; ρ floored at min_gap).
double khatibRepulsion(double gap, double gain, double influence, double min_gap);

/// The attraction k_a·sat((1 − s/‖e‖)·e, u_a): zero within s of the target.
Vec2 fieldAttraction(const Vec2& position, const Vec2& target, double stop_radius, const PotentialFieldParams& p);

/// The parts of u, for introspection.
struct PotentialFieldTerms {
  Vec2 attraction{0.0, 0.0}, obstacles{0.0, 0.0}, robots{0.0, 0.0}, damping{0.0, 0.0};
};

/// u for one robot from its perception (neighbours assumed of its own radius; the nearest hit of
/// each obstacle the ring sees). `walls` is reused storage.
PotentialFieldTerms potentialField(const Perception& perception, const PotentialFieldParams& p,
                                   std::vector<ObstacleReading>& walls);

}  // namespace swarmnav
