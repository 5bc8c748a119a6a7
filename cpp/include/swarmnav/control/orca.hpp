#pragma once
/// @file orca.hpp
/// Optimal reciprocal collision avoidance (van den Berg, Guy, Lin, Manocha, "Reciprocal n-body
/// collision avoidance", ISRR 2009): half-planes of permitted velocities from the neighbours in
/// view and from the robot's own ray hits, and the 2-D linear program with its 3-D fallback.
/// The structure follows RVO2's Agent::computeNewVelocity; everything here is in double.
#include <cstddef>
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// A half-plane of velocities: the permitted side is left of `direction` through `point`,
/// i.e. v is permitted when cross(direction, point − v) ≤ 0.
struct OrcaLine {
  Vec2 point{0.0, 0.0};      ///< a point on the boundary, m/s
  Vec2 direction{1.0, 0.0};  ///< unit direction of the boundary
};

/// ORCA's settings (RVO2's common setting by default).
struct OrcaParams {
  double time_horizon = 2.0;           ///< τ for robots, s
  double obstacle_time_horizon = 2.0;  ///< τ_obst for the ray hits, s
  double neighbour_distance = 0.0;     ///< neighbours farther than this are ignored; 0 = vision radius, m
  int max_neighbours = 10;             ///< nearest neighbours taken into account
  double safety_margin = 0.4;          ///< this times r is added to 2r (robots) and to r (ray hits)
};

/// The ORCA half-plane that robot i must respect against one disc (RVO2's agent line).
/// @param offset          q_j − q_i, m
/// @param relative_velocity p_i − p_j (own minus other: RVO2's sign), m/s
/// @param velocity        p_i, m/s (the line passes through p_i + responsibility·u)
/// @param combined_radius r_i + r_j (+ margin), m
/// @param horizon         τ, s
/// @param dt              step length, s (used when the discs already overlap)
/// @param responsibility  share of the correction this robot takes: ½ between robots, 1 against a static point
OrcaLine orcaDiscLine(const Vec2& offset, const Vec2& relative_velocity, const Vec2& velocity,
                      double combined_radius, double horizon, double dt, double responsibility);

/// The half-plane v·towards ≤ max_approach_speed (towards: a unit vector), as an OrcaLine.
OrcaLine orcaStepLine(const Vec2& towards, double max_approach_speed);

/// RVO2's linearProgram1: the best point on line `line_no` within the speed circle and the lines
/// before it. @return false when they leave nothing of the line.
bool orcaLinearProgram1(const std::vector<OrcaLine>& lines, std::size_t line_no, double radius,
                        const Vec2& optimum, bool direction_opt, Vec2& result);
/// RVO2's linearProgram2: the velocity closest to `optimum` (or farthest along it with
/// direction_opt) that satisfies every line and |v| ≤ radius.
/// @return lines.size() on success, else the index of the first line that could not be met
///         (result then holds the last feasible value).
std::size_t orcaLinearProgram2(const std::vector<OrcaLine>& lines, double radius, const Vec2& optimum,
                               bool direction_opt, Vec2& result);
/// RVO2's linearProgram3, the 3-D fallback: when the lines have no common point, the velocity
/// that violates the robot lines least (their largest signed distance minimal), keeping the first
/// `hard_lines` (the obstacle lines) hard. `scratch` is reused storage.
void orcaLinearProgram3(const std::vector<OrcaLine>& lines, std::size_t hard_lines, std::size_t begin_line,
                        double radius, Vec2& result, std::vector<OrcaLine>& scratch);

/// What one ORCA call found.
struct OrcaOutcome {
  Vec2 velocity{0.0, 0.0};   ///< the new velocity, |v| ≤ max speed, m/s
  int obstacle_lines = 0;    ///< ORCA half-planes from ray hits (the one-step contact lines not counted)
  int robot_lines = 0;       ///< half-planes from neighbours
  bool changed = false;      ///< the preferred velocity was not permitted
  bool infeasible = false;   ///< the 3-D fallback was needed
};

/// ORCA for one robot from its perception alone: neighbours within the neighbour distance (the
/// nearest max_neighbours of them, assumed to have the robot's own radius: the record carries no
/// other), and one static point per ray hit within reach (τ_obst·v_max + r), nearest first.
/// Added to RVO2's lines, as hard constraints: one-step contact lines for every neighbour and ray
/// hit within two steps' travel (close at most half the gap to a neighbour, all of it to a hit,
/// in one step), so that no two robots running this rule ever overlap.
/// `lines` and `scratch` are reused storage.
OrcaOutcome orcaVelocity(const Perception& p, const Vec2& preferred, const OrcaParams& params,
                         std::vector<OrcaLine>& lines, std::vector<OrcaLine>& scratch);

/// RVO2's preferred velocity: towards the target at max speed, and in the last step exactly onto it.
Vec2 orcaPreferredVelocity(const Vec2& position, const Vec2& target, double max_speed, double dt);

}  // namespace swarmnav
