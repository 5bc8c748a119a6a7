// The event-driven priority system (paper 2.5, SPEC 4.5): the event table with its precedence,
// and the evolution of a robot's own memory (trap detection and escape, avoidance side, arrival).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "swarmnav/control/obstacle_behaviour.hpp"
#include "swarmnav/control/priority.hpp"

using namespace swarmnav;

namespace {

/// A perception with storage for its readings. dt = 0.25 s keeps every clock sum exact.
struct Sensed {
  std::vector<NeighbourReading> neighbours;
  std::vector<ObstacleReading> obstacles;
  Perception p;
  Sensed() {
    p.position = Vec2(0, 0);
    p.target = Vec2(20, 0);
    p.goal_radius = 2.0;
    p.dt = 0.25;
  }
  /// A hit of ray k (of 32) at distance d.
  void hit(int k, double d) {
    const double a = 2 * M_PI * k / 32;
    obstacles.push_back({Vec2(d * std::cos(a), d * std::sin(a)), d, k});
  }
  double nearest() const {
    double n = 1e300;
    for (const auto& o : obstacles) n = std::min(n, o.distance);
    return n;
  }
  const Perception& get() {
    p.neighbours = {neighbours.data(), neighbours.size()};
    p.obstacles = {obstacles.data(), obstacles.size()};
    return p;
  }
};

/// A wall 1 m dead ahead whose left end is nearer (rays 29…2 hit: 2 hit rays left of ray 0, 3
/// right of it): chooseSide gives +1. mirror = −1 gives the mirror image (−1).
Sensed wallAhead(int mirror) {
  Sensed s;
  for (int k = -3; k <= 2; ++k) s.hit(((mirror * k) % 32 + 32) % 32, 1.0 / std::cos(2 * M_PI * k / 32));
  std::sort(s.obstacles.begin(), s.obstacles.end(),
            [](const ObstacleReading& a, const ObstacleReading& b) { return a.ray < b.ray; });
  return s;
}

}  // namespace

TEST(SelectEvent, EachEventFires) {
  const ControllerParams c;  // too_close 0.4 m, obstacle_near 2 m, crowded at 6
  EventInputs in;
  in.neighbours = 2;
  EXPECT_EQ(selectEvent(in, c), Event::Free);
  in.neighbours = 0;
  EXPECT_EQ(selectEvent(in, c), Event::Alone);
  in.neighbours = 6;
  EXPECT_EQ(selectEvent(in, c), Event::Crowded);
  in.neighbours = 5;
  EXPECT_EQ(selectEvent(in, c), Event::Free);
  in.nearest_obstacle = 1.9;
  EXPECT_EQ(selectEvent(in, c), Event::ObstacleNear);
  in.nearest_obstacle = 2.0;  // "closer than": not at
  EXPECT_EQ(selectEvent(in, c), Event::Free);
  in = EventInputs{};
  in.neighbours = 1;
  in.near_goal = true;
  EXPECT_EQ(selectEvent(in, c), Event::NearGoal);
  in.trapped = true;
  EXPECT_EQ(selectEvent(in, c), Event::Trapped);
  in.arrived = true;
  EXPECT_EQ(selectEvent(in, c), Event::Arrived);
  in.nearest_neighbour_gap = 0.3;
  EXPECT_EQ(selectEvent(in, c), Event::TooClose);
  in = EventInputs{};
  in.neighbours = 1;
  in.nearest_neighbour_gap = 0.4;  // "closer than": not at
  EXPECT_EQ(selectEvent(in, c), Event::Free);
}

// Precedence: too_close > arrived > trapped > near_goal > obstacle_near > crowded > alone > free.
// Starting with every condition true, switching off the winner each time reveals the next in line.
TEST(SelectEvent, Precedence) {
  const ControllerParams c;
  EventInputs in;
  in.arrived = in.trapped = in.near_goal = true;
  in.nearest_obstacle = 0.5;
  in.nearest_neighbour_gap = 0.1;
  in.neighbours = 8;
  EXPECT_EQ(selectEvent(in, c), Event::TooClose);
  in.nearest_neighbour_gap = 1e300;
  EXPECT_EQ(selectEvent(in, c), Event::Arrived);
  in.arrived = false;
  EXPECT_EQ(selectEvent(in, c), Event::Trapped);
  in.trapped = false;
  EXPECT_EQ(selectEvent(in, c), Event::NearGoal);
  in.near_goal = false;
  EXPECT_EQ(selectEvent(in, c), Event::ObstacleNear);
  in.nearest_obstacle = 1e300;
  EXPECT_EQ(selectEvent(in, c), Event::Crowded);
  // Alone vs crowded cannot both hold; alone beats free.
  in.neighbours = 0;
  EXPECT_EQ(selectEvent(in, c), Event::Alone);
  in.neighbours = 3;
  EXPECT_EQ(selectEvent(in, c), Event::Free);
}

TEST(SelectEvent, ThresholdsAreParameters) {
  ControllerParams c;
  c.obstacle_near_distance = 3.0;
  c.crowded_neighbours = 2;
  EventInputs in;
  in.nearest_obstacle = 2.5;
  in.neighbours = 1;
  EXPECT_EQ(selectEvent(in, c), Event::ObstacleNear);
  in.nearest_obstacle = 1e300;
  in.neighbours = 2;
  EXPECT_EQ(selectEvent(in, c), Event::Crowded);
}

TEST(UpdateMemory, ClockAndSpeedAverage) {
  ControllerParams c;  // speed_average_time 2 s
  Sensed s;
  s.p.velocity = Vec2(0.6, 0.8);  // 1 m/s
  PaperMemory m;
  updateMemory(m, s.get(), s.nearest(), c);
  // One step of the running average: 0 + (1 − 0)·(0.25/2).
  EXPECT_NEAR(m.average_speed, 0.125, 1e-12);
  EXPECT_EQ(m.time, 0.25);
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_NEAR(m.average_speed, 0.125 + 0.875 * 0.125, 1e-12);
  EXPECT_EQ(m.time, 0.5);
}

// Trapped after trap_time (4 s) without trap_progress (0.5 m) with an obstacle near. The first
// call records the best goal distance; each later call adds 0.25 s: 17 more calls give 4.25 s > 4.
TEST(UpdateMemory, TrappedAfterTrapTimeWithoutProgress) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  c.trap_speed = 0.0;  // only the no-progress rule
  Sensed s;
  s.hit(0, 1.0);
  PaperMemory m;
  for (int call = 1; call <= 17; ++call) {
    updateMemory(m, s.get(), s.nearest(), c);
    ASSERT_FALSE(m.trapped) << "call " << call;
  }
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.trapped);
  EXPECT_NEAR(m.trap_goal_distance, 20.0, 1e-12);
}

TEST(UpdateMemory, NoTrapWithoutAnObstacleOrNearTheGoal) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  c.trap_speed = 0.0;
  {
    Sensed s;  // no obstacle at all
    PaperMemory m;
    for (int call = 0; call < 40; ++call) updateMemory(m, s.get(), s.nearest(), c);
    EXPECT_FALSE(m.trapped);
  }
  {
    Sensed s;
    s.hit(0, 3.5);  // beyond trap_obstacle_distance (3 m)
    PaperMemory m;
    for (int call = 0; call < 40; ++call) updateMemory(m, s.get(), s.nearest(), c);
    EXPECT_FALSE(m.trapped);
  }
  {
    Sensed s;
    s.hit(0, 1.0);
    // Inside goal_radius + near_goal_margin of the goal.
    s.p.position = Vec2(20.0 - (s.p.goal_radius + c.near_goal_margin - 0.5), 0);
    PaperMemory m;
    for (int call = 0; call < 40; ++call) updateMemory(m, s.get(), s.nearest(), c);
    EXPECT_FALSE(m.trapped);
  }
}

// Progress resets the timer: moving 0.6 m closer every 3 s never lets 4 s pass without progress.
TEST(UpdateMemory, ProgressResetsTheTrapTimer) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  c.trap_speed = 0.0;
  Sensed s;
  s.hit(0, 1.0);
  PaperMemory m;
  for (int call = 0; call < 60; ++call) {
    s.p.position = Vec2(0.6 * (call / 12), 0);  // a 0.6 m jump every 12 calls (3 s)
    updateMemory(m, s.get(), s.nearest(), c);
    ASSERT_FALSE(m.trapped) << "call " << call;
  }
}

// Traps need an obstacle across the way to the target: one beside the way (ray 8, 90°) or a
// crowd alone never traps, however long the robot stalls.
TEST(UpdateMemory, NoTrapWhenTheWayToTheTargetIsOpen) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  Sensed s;
  s.hit(8, 1.0);
  PaperMemory m;
  for (int call = 0; call < 60; ++call) updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_FALSE(m.trapped);
}

// Slow: average speed below trap_speed once the clock passed speed_average_time (2 s): at rest,
// call 9 is the first with time 2.25 s > 2 s.
TEST(UpdateMemory, TrappedWhenSlow) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  c.trap_time = 1e6;  // only the slow rule
  Sensed s;
  s.hit(0, 1.0);
  PaperMemory m;
  for (int call = 1; call <= 8; ++call) {
    updateMemory(m, s.get(), s.nearest(), c);
    ASSERT_FALSE(m.trapped) << "call " << call;
  }
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.trapped);
}

// The escape ends once the robot is escape_progress (1 m) closer than where the trap began.
TEST(UpdateMemory, EscapeEndsAfterEscapeProgress) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  Sensed s;
  s.hit(0, 1.0);
  PaperMemory m;
  m.trapped = true;
  m.trap_goal_distance = 20.0;
  m.avoid_side = +1;
  s.p.position = Vec2(0.5, 0);  // 19.5 m: only 0.5 m of progress
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.trapped);
  EXPECT_EQ(m.avoid_side, +1);
  s.p.position = Vec2(1.1, 0);  // 18.9 m: 1.1 m closer
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_FALSE(m.trapped);
}

// Bug2-style exit: no farther than where the trap began and the ray towards the target free.
TEST(UpdateMemory, EscapeEndsWhenTheWayIsOpenAgain) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  PaperMemory m;
  m.trapped = true;
  m.trap_goal_distance = 20.0;
  m.avoid_side = +1;
  Sensed blocked;
  blocked.hit(0, 1.0);
  updateMemory(m, blocked.get(), blocked.nearest(), c);
  EXPECT_TRUE(m.trapped);
  Sensed beside;  // the wall is now beside the robot: ray 0 is free
  beside.hit(8, 1.0);
  beside.p.position = Vec2(0, 0.5);  // √(400.25) = 20.006 m: farther than 20, stays trapped
  updateMemory(m, beside.get(), beside.nearest(), c);
  EXPECT_TRUE(m.trapped);
  beside.p.position = Vec2(0.01, 0);  // 19.99 m
  updateMemory(m, beside.get(), beside.nearest(), c);
  EXPECT_FALSE(m.trapped);
}

TEST(UpdateMemory, EscapeEndsWhenTheWallIsLost) {
  ControllerParams c;  // side_memory_time 2 s
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  Sensed none;
  PaperMemory m;
  m.trapped = true;
  m.trap_goal_distance = 19.0;  // the robot (at 20 m) is farther than where the trap began
  m.since_obstacle = 0.0;
  for (int call = 1; call <= 8; ++call) {  // 8 × 0.25 = 2 s: not yet more than 2 s
    updateMemory(m, none.get(), none.nearest(), c);
    ASSERT_TRUE(m.trapped) << "call " << call;
  }
  updateMemory(m, none.get(), none.nearest(), c);
  EXPECT_FALSE(m.trapped);
}

TEST(UpdateMemory, EscapeTimeoutFlipsTheSide) {
  ControllerParams c;
  c.use_sensed_map = false;  // the escape without a map (ray test, Bug2-like exit, side flips)
  c.escape_timeout = 1.0;
  Sensed s;
  s.hit(0, 1.0);
  PaperMemory m;
  m.trapped = true;
  m.trap_goal_distance = 20.0;
  m.avoid_side = +1;
  for (int call = 1; call <= 4; ++call) {  // trapped_time 0.25 … 1.0: not more than 1 s
    updateMemory(m, s.get(), s.nearest(), c);
    ASSERT_EQ(m.avoid_side, +1) << "call " << call;
  }
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_EQ(m.avoid_side, -1);
  EXPECT_TRUE(m.trapped);
}

// The side is chosen when obstacles come into view, kept while they stay in view (even when the
// view would now choose the other side), and reset after side_memory_time out of view.
TEST(UpdateMemory, SideIsKeptWhileInViewAndResetAfterSideMemoryTime) {
  ControllerParams c;
  c.trap_time = 1e6;
  c.trap_speed = 0.0;
  Sensed left = wallAhead(+1), right = wallAhead(-1), none;
  ASSERT_EQ(chooseSide(left.get(), Vec2(1, 0)), +1);
  ASSERT_EQ(chooseSide(right.get(), Vec2(1, 0)), -1);
  PaperMemory m;
  updateMemory(m, none.get(), none.nearest(), c);
  EXPECT_EQ(m.avoid_side, 0);
  updateMemory(m, left.get(), left.nearest(), c);
  EXPECT_EQ(m.avoid_side, +1);
  for (int call = 0; call < 10; ++call) {
    updateMemory(m, right.get(), right.nearest(), c);
    ASSERT_EQ(m.avoid_side, +1);
  }
  for (int call = 1; call <= 8; ++call) {  // up to exactly 2 s out of view: kept
    updateMemory(m, none.get(), none.nearest(), c);
    ASSERT_EQ(m.avoid_side, +1) << "call " << call;
  }
  updateMemory(m, none.get(), none.nearest(), c);  // 2.25 s: forgotten
  EXPECT_EQ(m.avoid_side, 0);
  updateMemory(m, right.get(), right.nearest(), c);  // a fresh choice
  EXPECT_EQ(m.avoid_side, -1);
}

TEST(UpdateMemory, ArrivalIsLatched) {
  ControllerParams c;
  Sensed s;
  PaperMemory m;
  s.p.position = Vec2(17.5, 0);  // 2.5 m from the goal
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_FALSE(m.arrived);
  s.p.position = Vec2(18.0, 0);  // exactly the goal radius: arrived
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.arrived);
  s.p.position = Vec2(0, 0);  // far away again
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.arrived);
}

// With the sensed map (the default), trapped is no progress alone: no obstacle in view and
// near the goal too. 17 calls after the first add 4.25 s > trap_time (4 s).
TEST(UpdateMemory, NoProgressStartsPlanningEvenWithoutObstacleAndNearTheGoal) {
  ControllerParams c;
  c.trap_speed = 0.0;  // only the no-progress rule
  Sensed s;
  s.p.target = Vec2(4, 0);  // within goal_radius + near_goal_margin
  PaperMemory m;
  for (int call = 1; call <= 17; ++call) {
    updateMemory(m, s.get(), s.nearest(), c);
    EXPECT_FALSE(m.plan.planning) << call;
  }
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.plan.planning);
  EXPECT_FALSE(m.trapped);  // the old escape stays off
  // Arriving ends it.
  s.p.target = Vec2(1, 0);
  updateMemory(m, s.get(), s.nearest(), c);
  EXPECT_TRUE(m.arrived);
  EXPECT_FALSE(m.plan.planning);
}

TEST(UpdateMemory, ProgressKeepsPlanningOff) {
  ControllerParams c;
  c.trap_speed = 0.0;
  Sensed s;
  PaperMemory m;
  for (int call = 0; call < 40; ++call) {  // 0.6 m closer each call: always progress
    s.p.target = Vec2(50.0 - 0.6 * call, 0);
    updateMemory(m, s.get(), s.nearest(), c);
  }
  EXPECT_FALSE(m.plan.planning);
}
