// The paper controller (eq. 1) and its parameter registry: the priority table reaches
// Decision::weights, the force is α·u_target + β·u_group + γ·u_obstacle − δ·u_damping, every
// switch does what it says, and every parameter can be set and read by name.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/obstacle_behaviour.hpp"
#include "swarmnav/control/paper_controller.hpp"
#include "swarmnav/control/target_controller.hpp"

using namespace swarmnav;

namespace {

struct Sensed {
  std::vector<NeighbourReading> neighbours;
  std::vector<ObstacleReading> obstacles;
  Perception p;
  Sensed() {
    p.position = Vec2(0, 0);
    p.velocity = Vec2(0.5, 0.2);
    p.target = Vec2(50, 0);
    p.goal_radius = 2.0;
  }
  void neighbour(const Vec2& offset, const Vec2& rel = Vec2(0, 0)) { neighbours.push_back({offset, rel, offset.norm()}); }
  void hit(int k, double d) {
    const double a = 2 * M_PI * k / 32;
    obstacles.push_back({Vec2(d * std::cos(a), d * std::sin(a)), d, k});
  }
  const Perception& get() {
    p.neighbours = {neighbours.data(), neighbours.size()};
    p.obstacles = {obstacles.data(), obstacles.size()};
    return p;
  }
};

/// A table whose rows are all different, so that a wrong row cannot pass for the right one.
ControllerParams distinctRows() {
  ControllerParams c;
  c.near_goal_margin = 2.0;  // the near_goal case below sits 3 m from its goal
  c.too_close = {0.01, 0.02, 0.03, 0.04};
  c.arrived = {0.11, 0.12, 0.13, 0.14};
  c.trapped = {0.21, 0.22, 0.23, 0.24};
  c.near_goal = {0.31, 0.32, 0.33, 0.34};
  c.obstacle_near = {0.41, 0.42, 0.43, 0.44};
  c.crowded = {0.51, 0.52, 0.53, 0.54};
  c.alone = {0.61, 0.62, 0.63, 0.64};
  c.free = {0.71, 0.72, 0.73, 0.74};
  return c;
}

struct Case {
  const char* name;
  Event event;
  std::function<void(Sensed&, PaperMemory&)> setup;
};

std::vector<Case> eventCases() {
  return {
      {"too_close", Event::TooClose,  // surface gap 0.8 − 2·0.25 = 0.3 m < 0.4 m
       [](Sensed& s, PaperMemory&) { s.neighbour(Vec2(0.8, 0)); s.neighbour(Vec2(0, 3)); }},
      {"free", Event::Free, [](Sensed& s, PaperMemory&) { s.neighbour(Vec2(3, 0)); s.neighbour(Vec2(0, 3)); }},
      {"alone", Event::Alone, [](Sensed&, PaperMemory&) {}},
      {"crowded", Event::Crowded,
       [](Sensed& s, PaperMemory&) {
         for (int k = 0; k < 6; ++k) s.neighbour(3.0 * Vec2(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3)));
       }},
      {"obstacle_near", Event::ObstacleNear,
       [](Sensed& s, PaperMemory&) {
         s.hit(0, 1.5);
         s.neighbour(Vec2(0, 3));
       }},
      {"near_goal", Event::NearGoal, [](Sensed& s, PaperMemory&) { s.p.target = Vec2(3, 0); }},  // 3 ≤ 2 + 2
      {"arrived", Event::Arrived, [](Sensed& s, PaperMemory&) { s.p.target = Vec2(1, 0); }},   // 1 ≤ 2
      {"arrived_latched", Event::Arrived, [](Sensed&, PaperMemory& m) { m.arrived = true; }},
      {"trapped", Event::Trapped,
       [](Sensed& s, PaperMemory& m) {
         s.hit(0, 1.0);
         m.trapped = true;  // the escape without a map
         m.trap_goal_distance = 50.0;
         m.avoid_side = +1;
         m.plan.planning = true;  // with the map: a remembered wall across the way bends it
         for (double y = -3; y <= 3; y += 0.25) m.plan.map.addHit(Vec2(1.0, y));
       }},
  };
}

std::array<double, kMaxTerms> row(const Weights& w) { return {w.alpha, w.beta, w.gamma, w.delta}; }

}  // namespace

TEST(PaperController, EventNames) {
  const PaperController ctrl;
  const auto names = ctrl.eventNames();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(Event::Count));
  EXPECT_EQ(names, swarmnav::eventNames());
  EXPECT_EQ(names[int(Event::TooClose)], "too_close");
  EXPECT_EQ(names[int(Event::Arrived)], "arrived");
  EXPECT_EQ(names[int(Event::Trapped)], "trapped");
  EXPECT_EQ(names[int(Event::NearGoal)], "near_goal");
  EXPECT_EQ(names[int(Event::ObstacleNear)], "obstacle_near");
  EXPECT_EQ(names[int(Event::Crowded)], "crowded");
  EXPECT_EQ(names[int(Event::Alone)], "alone");
  EXPECT_EQ(names[int(Event::Free)], "free");
}

// With the default table too, the decision carries the row of the event it selected.
TEST(PaperController, DefaultParamsCarryTheirRow) {
  const ControllerParams c;
  const PaperController ctrl(c);
  for (const auto& k : eventCases()) {
    SCOPED_TRACE(k.name);
    Sensed s;
    PaperMemory m;
    k.setup(s, m);
    const Decision d = ctrl.decide(s.get(), m);
    EXPECT_EQ(d.event, int(k.event));
    EXPECT_EQ(d.weights, row(c.weightsFor(static_cast<Event>(d.event))));
  }
}

// Each event, provoked through the perception and memory only, selects its own row.
TEST(PaperController, EachEventSetsItsRowInTheDecision) {
  const ControllerParams c = distinctRows();
  const PaperController ctrl(c);
  for (const auto& k : eventCases()) {
    SCOPED_TRACE(k.name);
    Sensed s;
    PaperMemory m;
    k.setup(s, m);
    const Decision d = ctrl.decide(s.get(), m);
    EXPECT_EQ(d.event, int(k.event));
    EXPECT_EQ(d.weights, row(c.weightsFor(k.event)));
  }
}

TEST(PaperController, WithoutPriorityAlwaysTheFreeRow) {
  ControllerParams c = distinctRows();
  c.use_priority = false;
  const PaperController ctrl(c);
  for (const auto& k : eventCases()) {
    SCOPED_TRACE(k.name);
    Sensed s;
    PaperMemory m;
    k.setup(s, m);
    const Decision d = ctrl.decide(s.get(), m);
    EXPECT_EQ(d.event, int(Event::Free));
    EXPECT_EQ(d.weights, row(c.free));
  }
}

// Eq. 1 with the terms worked out from their own functions.
TEST(PaperController, ForceIsEquationOne) {
  ControllerParams c = distinctRows();
  c.use_sensed_map = false;  // eq. 2 as printed (the mapped target term is tested below)
  const PaperController ctrl(c);
  for (const auto& k : eventCases()) {
    SCOPED_TRACE(k.name);
    Sensed s;
    PaperMemory m;
    k.setup(s, m);
    const Perception& p = s.get();
    const Decision d = ctrl.decide(p, m);
    // Eq. 2, except for an arrived robot, whose target term makes room instead (tested below).
    const Vec2 target = m.arrived ? d.terms[int(PaperTerm::Target)] : targetForce(p.position, p.target, c.u_max);
    const Vec2 group = groupForce(p.neighbours, c.group_phi, c.d_formation, c.c1, c.group_law);
    Vec2 obstacle(0, 0);
    if (!p.obstacles.empty()) {
      std::vector<VirtualObstacle> v;
      clusterObstacles(p.obstacles, c.cluster_threshold * M_PI / 180, c.cluster_averaging, c.cluster_distance, v);
      const Vec2 to_goal = (p.target - p.position).normalized();
      obstacle = obstacleForce(v, p, m.avoid_side, m.trapped, to_goal, c).total();
      EXPECT_NE(obstacle, Vec2(0, 0));
    }
    EXPECT_NEAR((d.terms[int(PaperTerm::Target)] - target).norm(), 0.0, 1e-12);
    EXPECT_NEAR((d.terms[int(PaperTerm::Group)] - group).norm(), 0.0, 1e-12);
    EXPECT_NEAR((d.terms[int(PaperTerm::Obstacle)] - obstacle).norm(), 0.0, 1e-12);
    EXPECT_EQ(d.terms[int(PaperTerm::Damping)], p.velocity);
    const auto& w = d.weights;
    const Vec2 expected = w[0] * target + w[1] * group + w[2] * obstacle - w[3] * p.velocity;
    EXPECT_NEAR((d.force - expected).norm(), 0.0, 1e-12);
  }
}

TEST(PaperController, TermSwitches) {
  Sensed s;
  s.neighbour(Vec2(2, 0));
  s.hit(0, 1.0);
  s.hit(1, 1.0 / std::cos(2 * M_PI / 32));
  const Perception& p = s.get();
  {
    const PaperController on;
    PaperMemory m;
    const Decision d = on.decide(p, m);
    EXPECT_NE(d.terms[int(PaperTerm::Target)], Vec2(0, 0));
    EXPECT_NE(d.terms[int(PaperTerm::Group)], Vec2(0, 0));
    EXPECT_NE(d.terms[int(PaperTerm::Obstacle)], Vec2(0, 0));
    std::vector<VirtualObstacle> v;
    on.virtualObstacles(p, v);
    EXPECT_EQ(v.size(), 1u);  // 11.25° apart, under the 25° threshold
  }
  ControllerParams c;
  c.use_target = c.use_group = c.use_obstacle = false;
  {
    const PaperController off(c);
    PaperMemory m;
    const Decision d = off.decide(p, m);
    EXPECT_EQ(d.terms[int(PaperTerm::Target)], Vec2(0, 0));
    EXPECT_EQ(d.terms[int(PaperTerm::Group)], Vec2(0, 0));
    EXPECT_EQ(d.terms[int(PaperTerm::Obstacle)], Vec2(0, 0));
    EXPECT_NEAR((d.force + d.weights[3] * p.velocity).norm(), 0.0, 1e-12);  // damping only
  }
  ControllerParams nc;
  nc.use_clustering = false;
  {
    const PaperController raw(nc);
    PaperMemory m;
    std::vector<VirtualObstacle> v;
    raw.virtualObstacles(p, v);
    EXPECT_EQ(v.size(), 2u);  // every hit is its own obstacle
  }
}

TEST(PaperController, DecideAdvancesTheRobotsOwnMemory) {
  const PaperController ctrl;
  Sensed s;
  s.hit(0, 1.5);
  PaperMemory m;
  ctrl.decide(s.get(), m);
  EXPECT_NEAR(m.time, s.p.dt, 1e-15);
  EXPECT_EQ(m.since_obstacle, 0.0);
  EXPECT_NE(m.avoid_side, 0);  // chosen as the obstacle came into view
}

// Arrived robots back away to make room: inside goal_radius + arrived_clearance their target term
// pushes them away from the target (at most u_max, weaker farther out); just beyond it, nothing.
TEST(PaperController, ArrivedRobotsMakeRoom) {
  ControllerParams c;
  c.use_sensed_map = false;  // make-room belongs to the escape without a map
  c.arrived_clearance = 1.5;  // clear radius 2 + 1.5 = 3.5 m
  const PaperController ctrl(c);
  Sensed s;
  PaperMemory m;
  double previous = 1e300;
  for (double d : {0.5, 1.0, 2.0, 3.0}) {
    s.p.target = Vec2(-d, 0);  // the target lies d m behind the robot
    const Decision dec = ctrl.decide(s.get(), m);
    EXPECT_TRUE(m.arrived);
    EXPECT_EQ(dec.event, int(Event::Arrived));
    const Vec2 t = dec.terms[int(PaperTerm::Target)];
    EXPECT_GT(t.x(), 0.0) << "d = " << d;  // away from the target
    EXPECT_NEAR(t.y(), 0.0, 1e-12);
    EXPECT_LE(t.norm(), c.u_max + 1e-12);
    EXPECT_LT(t.norm(), previous) << "d = " << d;
    previous = t.norm();
  }
  s.p.target = Vec2(-3.6, 0);  // just outside the clear radius
  EXPECT_NEAR(ctrl.decide(s.get(), m).terms[int(PaperTerm::Target)].norm(), 0.0, 1e-12);
}

// With the map, a trapped robot's target term keeps eq. 2's magnitude but turns along its way
// round a remembered wall; the force is still eq. 1 of the decision's terms.
TEST(PaperController, TrappedTargetTermAimsAlongTheWayWithEquationTwosMagnitude) {
  const ControllerParams c;
  const PaperController ctrl(c);
  Sensed s;
  PaperMemory m;
  m.plan.planning = true;
  for (double y = -3; y <= 6; y += 0.25) m.plan.map.addHit(Vec2(3.0, y));  // wall x = 3, y −3…6
  const Decision d = ctrl.decide(s.get(), m);
  EXPECT_EQ(d.event, int(Event::Trapped));
  const Vec2 t = d.terms[int(PaperTerm::Target)];
  EXPECT_NEAR(t.norm(), targetForce(s.p.position, s.p.target, c.u_max).norm(), 1e-12);
  EXPECT_LT(t.y(), -1e-3);  // round the wall's nearer (lower) end, not straight at the goal
  const auto& w = d.weights;
  const Vec2 expected = w[0] * t + w[1] * d.terms[1] + w[2] * d.terms[2] - w[3] * d.terms[3];
  EXPECT_NEAR((d.force - expected).norm(), 0.0, 1e-12);
}

// With the map, arrived robots drift further in while they block nobody, and step out of the lane
// of a robot still coming.
TEST(PaperController, ArrivedRobotsDriftInAndClearTheLane) {
  const ControllerParams c;  // arrived_drift 0.5, yield_lane 2.5
  const PaperController ctrl(c);
  Sensed s;
  s.p.target = Vec2(-1.5, 0);  // arrived, 1.5 m from the target
  PaperMemory m;
  Decision d = ctrl.decide(s.get(), m);
  EXPECT_EQ(d.event, int(Event::Arrived));
  EXPECT_NEAR((d.terms[int(PaperTerm::Target)] - c.arrived_drift * Vec2(-1.5, 0)).norm(), 0.0, 1e-12);
  // A robot at (6, −0.5) comes in: this one is 0.1 m off its line to the target, 6.02 m along
  // (the lane reaches 7.52 − 2 + 1 = 6.52 m).
  s.neighbour(Vec2(6.0, -0.5));
  d = ctrl.decide(s.get(), m);
  const Vec2 aside = d.terms[int(PaperTerm::Target)] - c.arrived_drift * Vec2(-1.5, 0);
  EXPECT_GT(aside.y(), 1.0);               // pushed away from that line (it passes below)
  EXPECT_NEAR(aside.x(), aside.y() * 0.5 / 7.5, 0.05);  // perpendicular to the line, direction (−7.5, 0.5)
}

TEST(TargetController, TargetMinusDamping) {
  const TargetController ctrl(10.0, 0.5);
  Sensed s;
  s.p.target = Vec2(35, 0);
  s.p.velocity = Vec2(1, 0);
  ClockMemory m;
  const Decision d = ctrl.decide(s.get(), m);
  EXPECT_NEAR(d.force.x(), 10.0 - 0.5, 1e-12);
  EXPECT_NEAR(d.force.y(), 0.0, 1e-12);
}

// ---- Parameter registry ----

namespace {

using Getter = std::function<double(const ControllerParams&)>;

/// Reads the core parameters straight from their fields, independently of the registry: the
/// paper's shapes and gains, the clustering choices, the switches, and every row of the table.
std::map<std::string, Getter> fieldTable() {
  using C = ControllerParams;
  std::map<std::string, Getter> t = {
      {"u_max", [](const C& c) { return c.u_max; }},
      {"group_a", [](const C& c) { return c.group_phi.a; }},
      {"group_b", [](const C& c) { return c.group_phi.b; }},
      {"group_c", [](const C& c) { return c.group_phi.c; }},
      {"d_formation", [](const C& c) { return c.d_formation; }},
      {"c1", [](const C& c) { return c.c1; }},
      {"group_law", [](const C& c) { return double(int(c.group_law)); }},
      {"obstacle_a", [](const C& c) { return c.obstacle_phi.a; }},
      {"obstacle_b", [](const C& c) { return c.obstacle_phi.b; }},
      {"obstacle_c", [](const C& c) { return c.obstacle_phi.c; }},
      {"obstacle_safe_distance", [](const C& c) { return c.obstacle_safe_distance; }},
      {"perp_gain", [](const C& c) { return c.perp_gain; }},
      {"gyro_gain", [](const C& c) { return c.gyro_gain; }},
      {"cluster_threshold", [](const C& c) { return c.cluster_threshold; }},
      {"cluster_averaging", [](const C& c) { return double(int(c.cluster_averaging)); }},
      {"cluster_distance", [](const C& c) { return double(int(c.cluster_distance)); }},
      {"side_memory_time", [](const C& c) { return c.side_memory_time; }},
      {"obstacle_near_distance", [](const C& c) { return c.obstacle_near_distance; }},
      {"crowded_neighbours", [](const C& c) { return c.crowded_neighbours; }},
      {"near_goal_margin", [](const C& c) { return c.near_goal_margin; }},
      {"speed_average_time", [](const C& c) { return c.speed_average_time; }},
      {"trap_speed", [](const C& c) { return c.trap_speed; }},
      {"trap_time", [](const C& c) { return c.trap_time; }},
      {"trap_progress", [](const C& c) { return c.trap_progress; }},
      {"trap_obstacle_distance", [](const C& c) { return c.trap_obstacle_distance; }},
      {"escape_progress", [](const C& c) { return c.escape_progress; }},
      {"escape_timeout", [](const C& c) { return c.escape_timeout; }},
      {"use_target", [](const C& c) { return c.use_target ? 1.0 : 0.0; }},
      {"use_group", [](const C& c) { return c.use_group ? 1.0 : 0.0; }},
      {"use_obstacle", [](const C& c) { return c.use_obstacle ? 1.0 : 0.0; }},
      {"use_clustering", [](const C& c) { return c.use_clustering ? 1.0 : 0.0; }},
      {"use_perpendicular", [](const C& c) { return c.use_perpendicular ? 1.0 : 0.0; }},
      {"use_gyroscopic", [](const C& c) { return c.use_gyroscopic ? 1.0 : 0.0; }},
      {"use_priority", [](const C& c) { return c.use_priority ? 1.0 : 0.0; }},
  };
  // α β γ δ of every event row, named <letter>_<event name>.
  const auto& names = swarmnav::eventNames();
  for (int e = 0; e < int(Event::Count); ++e) {
    const Event ev = static_cast<Event>(e);
    t["alpha_" + names[e]] = [ev](const C& c) { return c.weightsFor(ev).alpha; };
    t["beta_" + names[e]] = [ev](const C& c) { return c.weightsFor(ev).beta; };
    t["gamma_" + names[e]] = [ev](const C& c) { return c.weightsFor(ev).gamma; };
    t["delta_" + names[e]] = [ev](const C& c) { return c.weightsFor(ev).delta; };
  }
  return t;
}

/// Every registered parameter's value, read through the registry.
std::map<std::string, double> snapshot(const ControllerParams& c) {
  std::map<std::string, double> s;
  for (const auto& p : controllerParameters()) s[p.name] = getParameter(c, p.name);
  return s;
}

double newValueFor(const ParamInfo& p, double current) {
  if (p.kind == ParamInfo::Bool) return 1.0 - current;
  if (p.kind == ParamInfo::Choice) return std::fmod(current + 1.0, double(p.choices.size()));
  for (double v : {current + 0.5, current - 0.5, (p.min + p.max) / 2})
    if (v >= p.min && v <= p.max && v != current) return v;
  return current;
}

}  // namespace

TEST(Registry, CoreParametersAreRegisteredUnderUniqueNames) {
  const auto table = fieldTable();
  std::map<std::string, int> seen;
  for (const auto& p : controllerParameters()) {
    ++seen[p.name];
    EXPECT_FALSE(p.description.empty()) << p.name;
    EXPECT_FALSE(p.unit.empty()) << p.name;
    if (p.kind == ParamInfo::Choice) {
      EXPECT_GE(p.choices.size(), 2u) << p.name;
    }
  }
  for (const auto& [name, n] : seen) EXPECT_EQ(n, 1) << name;
  for (const auto& entry : table) EXPECT_TRUE(seen.count(entry.first)) << "registry misses " << entry.first;
}

// Each name sets its own field and nothing else; get returns what was set.
TEST(Registry, EveryNameRoundTripsAndTouchesOnlyItsField) {
  const auto table = fieldTable();
  const ControllerParams defaults;
  const auto before_all = snapshot(defaults);
  for (const auto& p : controllerParameters()) {
    SCOPED_TRACE(p.name);
    ControllerParams c;
    const double before = getParameter(c, p.name);
    if (table.count(p.name)) {
      EXPECT_EQ(before, table.at(p.name)(defaults));
    }
    const double v = newValueFor(p, before);
    ASSERT_NE(v, before);
    setParameter(c, p.name, v);
    EXPECT_EQ(getParameter(c, p.name), v);
    if (table.count(p.name)) {
      EXPECT_EQ(table.at(p.name)(c), v) << "the registry writes another field";
    }
    for (const auto& [other, get] : table)
      if (other != p.name) {
        EXPECT_EQ(get(c), get(defaults)) << "setting " << p.name << " changed field " << other;
      }
    for (const auto& [other, value] : snapshot(c))
      if (other != p.name) {
        EXPECT_EQ(value, before_all.at(other)) << "setting " << p.name << " changed " << other;
      }
  }
}

TEST(Registry, UnknownNamesThrow) {
  ControllerParams c;
  EXPECT_THROW(setParameter(c, "no_such_parameter", 1.0), std::invalid_argument);
  EXPECT_THROW(getParameter(c, "no_such_parameter"), std::invalid_argument);
  EXPECT_THROW(getParameter(c, "U_MAX"), std::invalid_argument);
  try {
    setParameter(c, "d_formaton", 3.0);
    ADD_FAILURE() << "a misspelt name was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d_formaton"), std::string::npos) << e.what();
  }
}

TEST(Registry, OutOfRangeAndMalformedValuesThrowAndChangeNothing) {
  const auto before = snapshot(ControllerParams{});
  auto rejects = [&](const std::string& name, double v) {
    ControllerParams c;
    try {
      setParameter(c, name, v);
      ADD_FAILURE() << name << " = " << v << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_EQ(snapshot(c), before) << name << " = " << v << " changed something";
  };
  rejects("u_max", -1.0);
  rejects("d_formation", -0.1);
  rejects("cluster_threshold", 181.0);
  rejects("cluster_threshold", -1.0);
  rejects("alpha_free", -0.5);
  rejects("delta_arrived", 101.0);
  rejects("speed_average_time", 0.0);
  rejects("crowded_neighbours", 0.0);
  rejects("use_priority", 2.0);
  rejects("use_priority", 0.5);
  rejects("group_law", 3.0);
  rejects("group_law", 1.5);
  rejects("cluster_averaging", -1.0);
  rejects("c1", std::nan(""));
  rejects("trap_time", HUGE_VAL);
  // Every bounded parameter rejects a value just outside either bound.
  for (const auto& p : controllerParameters()) {
    if (p.min > -1e299) rejects(p.name, p.min - 1.0);
    if (p.max < 1e299) rejects(p.name, p.max + 1.0);
  }
}

TEST(Registry, ChoicesAreNamedInOrder) {
  for (const auto& p : controllerParameters()) {
    if (p.name == "group_law") {
      EXPECT_EQ(p.choices, (std::vector<std::string>{"signed", "derivative", "literal"}));
    }
    if (p.name == "cluster_averaging") {
      EXPECT_EQ(p.choices, (std::vector<std::string>{"plain", "weighted"}));
    }
    if (p.name == "cluster_distance") {
      EXPECT_EQ(p.choices, (std::vector<std::string>{"nearest", "average"}));
    }
  }
}

TEST(Registry, PotentialFieldBaseline) {
  const ControllerParams pf = potentialFieldParams();
  EXPECT_FALSE(pf.use_clustering);
  EXPECT_FALSE(pf.use_perpendicular);
  EXPECT_FALSE(pf.use_gyroscopic);
  EXPECT_FALSE(pf.use_priority);
  EXPECT_FALSE(pf.use_sensed_map);
  // Attraction and repulsion stay.
  EXPECT_TRUE(pf.use_target);
  EXPECT_TRUE(pf.use_group);
  EXPECT_TRUE(pf.use_obstacle);
  // Nothing else differs from the defaults.
  const auto defaults = snapshot(ControllerParams{});
  for (const auto& [name, value] : snapshot(pf))
    if (name != "use_clustering" && name != "use_perpendicular" && name != "use_gyroscopic" && name != "use_priority" &&
        name != "use_sensed_map") {
      EXPECT_EQ(value, defaults.at(name)) << name;
    }
}
