#pragma once
/// @file controller_params.hpp
/// Every parameter of the paper controller, with a name, a unit and a documented default.
/// The registry lets scenario files and Python set any of them by name.
#include <functional>
#include <string>
#include <vector>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/registry.hpp"

namespace swarmnav {

/// Priority coefficients of eq. 1 for one event.
struct Weights {
  double alpha = 1.0, beta = 1.0, gamma = 1.0, delta = 0.5;
};

/// The priority events, in order of precedence (highest first).
enum class Event : int { TooClose = 0, Arrived, Trapped, NearGoal, ObstacleNear, Crowded, Alone, Free, Count };
/// Names of the events, indexed by Event.
const std::vector<std::string>& eventNames();

/// All parameters of the paper controller. Defaults are the paper's values where it gives one.
struct ControllerParams {
  // Target (eq. 2)
  double u_max = 10.0;  ///< saturation of the target force, m/s²
  // Group (eqs. 3–4)
  PhiShape group_phi{3.0, 45.0, 1.807};
  double d_formation = 4.0;  ///< desired neighbour distance, m
  double c1 = 0.3;           ///< velocity-matching gain, 1/s
  GroupLaw group_law = GroupLaw::Signed;
  // Obstacles (eq. 5)
  PhiShape obstacle_phi{0.0, 150.0, 0.5};
  double obstacle_safe_distance = 1.2;  ///< F_p acts closer than this (robot centre to surface), m
  double perp_gain = 6.0;    ///< |F_⊥| at close range, m/s²
  double gyro_gain = 2.0;    ///< F_g gain, m/s (times approach speed over clearance)
  double follow_distance = 1.8;  ///< trapped: wall following treats rays blocked within this as wall, m
  // Clustering agent (paper 2.4)
  double cluster_threshold = 25.0;  ///< merge vectors closer than this angle, degrees
  ClusterAveraging cluster_averaging = ClusterAveraging::Plain;
  ClusterDistance cluster_distance = ClusterDistance::Nearest;
  ClusterOrder cluster_order = ClusterOrder::SmallestFirst;  ///< measured better than Sequential (docs)
  // Memory and events (paper 2.5)
  double side_memory_time = 2.0;        ///< keep the F_⊥ side this long after obstacles leave view, s
  double too_close_gap = 0.4;           ///< event too_close when a neighbour's surface is closer, m
  double obstacle_near_distance = 2.0;  ///< event obstacle_near when a ray hit is closer, m
  double crowded_neighbours = 6;        ///< event crowded at this many neighbours or more
  double near_goal_margin = 4.0;        ///< event near_goal within goal_radius + this, m
  double arrived_clearance = 1.5;       ///< arrived robots back away to goal_radius + this, m
  double arrived_band = 4.0;            ///< ...and are pulled back when farther than that plus this, m
  double speed_average_time = 2.0;      ///< time constant of the own-speed average, s
  double trap_speed = 0.3;              ///< trapped when the average speed stays below this, m/s
  double trap_time = 4.0;               ///< ...or no progress of trap_progress for this long, s
  double trap_progress = 0.5;           ///< progress towards the goal that resets the trap timer, m
  double trap_obstacle_distance = 3.0;  ///< only trapped with an obstacle this close, m
  double escape_progress = 1.0;         ///< the escape ends once this much closer than at its start, m
  double escape_timeout = 40.0;         ///< an escape that gets no closer for this long flips side, s
  // Own sensed map and the way out of traps (docs/controller.md, "Escaping traps")
  double map_cell = 0.5;                ///< cell of the robot's own map of what its rays hit, m
  double replan_interval = 2.0;         ///< the way is planned again at least this often, s
  double plan_margin = 10.0;            ///< the search box: known cells, robot and goal grown by this, m
  double lookahead = 4.0;               ///< steer at the farthest way point this far along the way, m
  double yield_lane = 2.5;              ///< arrived robots clear a lane this wide each side of a coming robot's line to the goal, m
  double arrived_drift = 0.5;           ///< arrived robots' pull further in (a fraction of eq. 2)
  double keep_right = 0.5;              ///< against an oncoming robot ahead, bend the heading right by atan(this)
  bool arrived_settle = false;          ///< arrived robots with nothing to make way for stop (docs/controller.md; off: costs arrivals in dead ends)
  // Priority table (event → α, β, γ, δ)
  Weights too_close{0.3, 5.0, 3.0, 1.0};
  Weights arrived{1.0, 0.1, 1.0, 2.0};
  Weights trapped{1.0, 0.6, 1.5, 0.5};
  Weights near_goal{2.5, 0.2, 1.0, 1.0};
  Weights obstacle_near{0.7, 1.0, 1.5, 0.5};
  Weights crowded{0.8, 1.5, 1.0, 1.0};
  Weights alone{1.0, 1.0, 1.0, 0.3};
  Weights free{1.0, 1.0, 1.0, 0.5};
  // Switches, for ablations and the classic baseline
  bool use_target = true, use_group = true, use_obstacle = true;
  bool use_clustering = true, use_perpendicular = true, use_gyroscopic = true, use_priority = true;
  bool use_sensed_map = true;  ///< off: the earlier escape (ray-ring wall following, side flips)

  /// The table entry for an event.
  const Weights& weightsFor(Event e) const;
};

/// The classic potential-field baseline: attraction + repulsion, no clustering, no F_⊥, no F_g,
/// no priority system (always the `free` weights).
ControllerParams potentialFieldParams();

/// One named parameter, for scenario files and Python.
struct ParamInfo {
  enum Kind { Float, Bool, Choice };
  std::string name, unit, description;
  Kind kind = Float;
  std::vector<std::string> choices;  ///< for Choice: the value names, index = stored value
  double min = -1e300, max = 1e300;  ///< allowed range for Float
  std::function<double(const ControllerParams&)> get;
  std::function<void(ControllerParams&, double)> set;
};

/// Every parameter, in documentation order.
const std::vector<ParamInfo>& controllerParameters();
/// The row as the registry's parameter table holds it, with its value in `defaults` as default.
ParameterSpec parameterSpec(const ParamInfo& info, const ControllerParams& defaults);
/// Sets parameter `name` to `value` (bools 0/1, choices by index), checked as the registry checks.
/// @throws std::invalid_argument for an unknown name or a value out of range.
void setParameter(ControllerParams& params, const std::string& name, double value);
/// Reads parameter `name`. @throws std::invalid_argument for an unknown name.
double getParameter(const ControllerParams& params, const std::string& name);

}  // namespace swarmnav
