// The parameter registry: one row per parameter, so docs, scenario files and Python agree.
#include "swarmnav/control/controller_params.hpp"

#include <cmath>
#include <stdexcept>

namespace swarmnav {
namespace {

// Ranges are wide but finite: beyond them φ and the forces overflow to NaN within a step.
ParamInfo number(std::string name, std::string unit, std::string description, double ControllerParams::*field,
                 double min = 0.0, double max = 1e4) {
  ParamInfo p;
  p.name = std::move(name);
  p.unit = std::move(unit);
  p.description = std::move(description);
  p.min = min;
  p.max = max;
  p.get = [field](const ControllerParams& c) { return c.*field; };
  p.set = [field](ControllerParams& c, double v) { c.*field = v; };
  return p;
}

ParamInfo shape(std::string name, std::string description, PhiShape ControllerParams::*field,
                double PhiShape::*part, double min) {
  ParamInfo p;
  p.name = std::move(name);
  p.unit = "-";
  p.description = std::move(description);
  p.min = min;
  p.max = 1e4;
  p.get = [field, part](const ControllerParams& c) { return (c.*field).*part; };
  p.set = [field, part](ControllerParams& c, double v) { (c.*field).*part = v; };
  return p;
}

ParamInfo flag(std::string name, std::string description, bool ControllerParams::*field) {
  ParamInfo p;
  p.name = std::move(name);
  p.unit = "bool";
  p.description = std::move(description);
  p.kind = ParamInfo::Bool;
  p.min = 0;
  p.max = 1;
  p.get = [field](const ControllerParams& c) { return c.*field ? 1.0 : 0.0; };
  p.set = [field](ControllerParams& c, double v) { c.*field = v != 0.0; };
  return p;
}

template <class E>
ParamInfo choice(std::string name, std::string description, E ControllerParams::*field,
                 std::vector<std::string> choices) {
  ParamInfo p;
  p.name = std::move(name);
  p.unit = "choice";
  p.description = std::move(description);
  p.kind = ParamInfo::Choice;
  p.min = 0;
  p.max = static_cast<double>(choices.size() - 1);
  p.choices = std::move(choices);
  p.get = [field](const ControllerParams& c) { return static_cast<double>(static_cast<int>(c.*field)); };
  p.set = [field](ControllerParams& c, double v) { c.*field = static_cast<E>(static_cast<int>(v)); };
  return p;
}

void addWeights(std::vector<ParamInfo>& out, const std::string& event, Weights ControllerParams::*row) {
  const char* letters[4] = {"alpha", "beta", "gamma", "delta"};
  const char* terms[4] = {"target", "group", "obstacle", "damping"};
  double Weights::*parts[4] = {&Weights::alpha, &Weights::beta, &Weights::gamma, &Weights::delta};
  for (int k = 0; k < 4; ++k) {
    ParamInfo p;
    p.name = std::string(letters[k]) + "_" + event;
    p.unit = "-";
    p.description = std::string("weight of the ") + terms[k] + " term in event " + event;
    p.min = 0.0;
    p.max = 100.0;
    auto part = parts[k];
    p.get = [row, part](const ControllerParams& c) { return (c.*row).*part; };
    p.set = [row, part](ControllerParams& c, double v) { (c.*row).*part = v; };
    out.push_back(std::move(p));
  }
}

std::vector<ParamInfo> makeRegistry() {
  using C = ControllerParams;
  std::vector<ParamInfo> r;
  r.push_back(number("u_max", "m/s^2", "saturation of the target force (eq. 2)", &C::u_max, 0.0));
  r.push_back(shape("group_a", "phi shape a of the group term (eq. 4)", &C::group_phi, &PhiShape::a, 0.0));
  r.push_back(shape("group_b", "phi shape b of the group term (eq. 4)", &C::group_phi, &PhiShape::b, 0.0));
  r.push_back(shape("group_c", "phi shape c of the group term (eq. 4)", &C::group_phi, &PhiShape::c, -1e4));
  r.push_back(number("d_formation", "m", "desired distance between neighbours (eq. 3)", &C::d_formation, 0.0));
  r.push_back(number("c1", "1/s", "velocity matching gain (eq. 3)", &C::c1, 0.0));
  r.push_back(choice("group_law", "force from phi: signed phi (default), phi' (Olfati-Saber), literal phi",
                     &C::group_law, {"signed", "derivative", "literal"}));
  r.push_back(shape("obstacle_a", "phi shape a of F_p", &C::obstacle_phi, &PhiShape::a, 0.0));
  r.push_back(shape("obstacle_b", "phi shape b of F_p", &C::obstacle_phi, &PhiShape::b, 0.0));
  r.push_back(shape("obstacle_c", "phi shape c of F_p", &C::obstacle_phi, &PhiShape::c, -1e4));
  r.push_back(number("obstacle_safe_distance", "m", "F_p acts when the surface is closer than this to the robot centre",
                     &C::obstacle_safe_distance, 0.0));
  r.push_back(number("perp_gain", "m/s^2", "magnitude of F_perp at close range", &C::perp_gain));
  r.push_back(number("gyro_gain", "m/s", "gain of the gyroscopic force F_g", &C::gyro_gain));
  r.push_back(number("follow_distance", "m", "trapped: wall following counts a ray hit closer than this as wall",
                     &C::follow_distance));
  r.push_back(number("cluster_threshold", "deg", "clustering merges vectors closer than this angle",
                     &C::cluster_threshold, 0.0, 180.0));
  r.push_back(choice("cluster_averaging", "plain pairwise average (chains along walls) or count-weighted",
                     &C::cluster_averaging, {"plain", "weighted"}));
  r.push_back(choice("cluster_distance", "distance a virtual obstacle keeps for F_p: nearest hit or average",
                     &C::cluster_distance, {"nearest", "average"}));
  r.push_back(choice("cluster_order", "merge order: round the ring (chains along walls) or smallest angle first",
                     &C::cluster_order, {"sequential", "smallest_first"}));
  r.push_back(number("side_memory_time", "s", "keep the F_perp side this long after obstacles leave view",
                     &C::side_memory_time));
  r.push_back(number("too_close_gap", "m", "event too_close: a neighbour's surface closer than this (own radius assumed for both)",
                     &C::too_close_gap));
  r.push_back(number("obstacle_near_distance", "m", "event obstacle_near: a ray hit closer than this",
                     &C::obstacle_near_distance));
  r.push_back(number("crowded_neighbours", "count", "event crowded: at least this many neighbours",
                     &C::crowded_neighbours, 1.0));
  r.push_back(number("near_goal_margin", "m", "event near_goal: within goal_radius + this", &C::near_goal_margin));
  r.push_back(number("arrived_clearance", "m",
                     "arrived robots back away from the target to goal_radius + this (their target term)",
                     &C::arrived_clearance));
  r.push_back(number("arrived_band", "m",
                     "arrived robots are pulled back gently beyond goal_radius + arrived_clearance + this",
                     &C::arrived_band));
  r.push_back(number("speed_average_time", "s", "time constant of the running average of own speed",
                     &C::speed_average_time, 1e-6));
  r.push_back(number("trap_speed", "m/s", "trapped when the average speed stays below this", &C::trap_speed));
  r.push_back(number("trap_time", "s", "trapped after this long without trap_progress", &C::trap_time));
  r.push_back(number("trap_progress", "m", "progress towards the goal that resets the trap timer",
                     &C::trap_progress));
  r.push_back(number("trap_obstacle_distance", "m", "trapped only with an obstacle closer than this",
                     &C::trap_obstacle_distance));
  r.push_back(number("escape_progress", "m", "an escape ends this much closer to the goal than it began",
                     &C::escape_progress));
  r.push_back(number("escape_timeout", "s", "an escape that gets no closer to the goal for this long flips the side", &C::escape_timeout, 1e-6));
  r.push_back(number("map_cell", "m", "cell of the robot's own map of what its rays hit", &C::map_cell, 0.05, 10));
  r.push_back(number("replan_interval", "s", "the way over the own map is planned again at least this often",
                     &C::replan_interval, 0.03));
  r.push_back(number("plan_margin", "m", "the way is searched in the box round the known cells, robot and goal grown by this",
                     &C::plan_margin, 0.0, 100));
  r.push_back(number("lookahead", "m", "steer at the farthest way point this far along the way that is in straight reach",
                     &C::lookahead));
  r.push_back(number("yield_lane", "m", "arrived robots clear a lane this wide each side of a coming robot's line to the goal",
                     &C::yield_lane));
  r.push_back(number("arrived_drift", "-", "arrived robots drift further in with this fraction of the target force (eq. 2)",
                     &C::arrived_drift, 0.0, 100));
  r.push_back(number("keep_right", "-", "against an oncoming robot ahead the heading bends right by atan(this)",
                     &C::keep_right, 0.0, 100));
  r.push_back(flag("arrived_settle", "arrived robots stop when they block no lane, nobody is too close and no neighbour in sight is still coming",
                   &C::arrived_settle));
  addWeights(r, "too_close", &C::too_close);
  addWeights(r, "arrived", &C::arrived);
  addWeights(r, "trapped", &C::trapped);
  addWeights(r, "near_goal", &C::near_goal);
  addWeights(r, "obstacle_near", &C::obstacle_near);
  addWeights(r, "crowded", &C::crowded);
  addWeights(r, "alone", &C::alone);
  addWeights(r, "free", &C::free);
  r.push_back(flag("use_target", "target term on", &C::use_target));
  r.push_back(flag("use_group", "group term on", &C::use_group));
  r.push_back(flag("use_obstacle", "obstacle term on", &C::use_obstacle));
  r.push_back(flag("use_clustering", "clustering agent on (off: every ray hit is its own obstacle)",
                   &C::use_clustering));
  r.push_back(flag("use_perpendicular", "F_perp on", &C::use_perpendicular));
  r.push_back(flag("use_gyroscopic", "F_g on", &C::use_gyroscopic));
  r.push_back(flag("use_priority", "priority system on (off: always the free weights)", &C::use_priority));
  r.push_back(flag("use_sensed_map", "escape traps by the own sensed map (off: ray-ring wall following)",
                   &C::use_sensed_map));
  return r;
}

const ParamInfo& find(const std::string& name) {
  for (const auto& p : controllerParameters())
    if (p.name == name) return p;
  throw std::invalid_argument("controller." + name + ": unknown controller parameter");
}

}  // namespace

const std::vector<std::string>& eventNames() {
  static const std::vector<std::string> names = {"too_close", "arrived", "trapped", "near_goal", "obstacle_near",
                                                 "crowded", "alone",   "free"};
  return names;
}

const Weights& ControllerParams::weightsFor(Event e) const {
  switch (e) {
    case Event::TooClose: return too_close;
    case Event::Arrived: return arrived;
    case Event::Trapped: return trapped;
    case Event::NearGoal: return near_goal;
    case Event::ObstacleNear: return obstacle_near;
    case Event::Crowded: return crowded;
    case Event::Alone: return alone;
    default: return free;
  }
}

ControllerParams potentialFieldParams() {
  ControllerParams p;
  p.use_clustering = false;
  p.use_perpendicular = false;
  p.use_gyroscopic = false;
  p.use_priority = false;
  p.use_sensed_map = false;
  return p;
}

const std::vector<ParamInfo>& controllerParameters() {
  static const std::vector<ParamInfo> registry = makeRegistry();
  return registry;
}

ParameterSpec parameterSpec(const ParamInfo& p, const ControllerParams& defaults) {
  ParameterSpec s;
  s.name = p.name;
  s.unit = p.unit;
  s.description = p.description;
  s.type = p.kind == ParamInfo::Bool ? ParameterSpec::Bool
           : p.kind == ParamInfo::Choice ? ParameterSpec::Choice : ParameterSpec::Float;
  s.choices = p.choices;
  s.min = p.min;
  s.max = p.max;
  s.default_value = p.get(defaults);
  return s;
}

void setParameter(ControllerParams& params, const std::string& name, double value) {
  const ParamInfo& p = find(name);
  checkParameter(parameterSpec(p, params), value);
  p.set(params, value);
}

double getParameter(const ControllerParams& params, const std::string& name) { return find(name).get(params); }

}  // namespace swarmnav
