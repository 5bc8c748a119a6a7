// Bug2: the leave rule worked by hand, the hit point, and the boundary-following velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmnav/control/bug.hpp"

using namespace swarmnav;

namespace {
BugMemory followingSince(double hit_goal_distance) {
  BugMemory m;
  m.started = true;
  m.mline_start = Vec2(0, 0);
  m.following = true;
  m.hit_goal_distance = hit_goal_distance;
  return m;
}
}  // namespace

// m-line (0,0) → (10,0), hit 8 m from the target, margin 0.5: leave at (4, 0.1) — 0.1 m off the
// line, 6.0008 m < 7.5 m from the target, way free.
TEST(BugLeave, OnTheMlineAndCloserLeaves) {
  const BugParams p;
  const BugMemory m = followingSince(8.0);
  EXPECT_TRUE(bugShouldLeave(Vec2(4, 0.1), Vec2(10, 0), m, 1, 1, true, p));
  EXPECT_FALSE(bugShouldLeave(Vec2(4, 0.1), Vec2(10, 0), m, 1, 1, false, p));   // way blocked
  EXPECT_FALSE(bugShouldLeave(Vec2(4, 1.0), Vec2(10, 0), m, 1, 1, true, p));    // off the line
  EXPECT_FALSE(bugShouldLeave(Vec2(2.4, 0.0), Vec2(10, 0), m, 1, 1, true, p));  // 7.6 m: not 0.5 closer
  EXPECT_TRUE(bugShouldLeave(Vec2(2.6, 0.0), Vec2(10, 0), m, 1, 1, true, p));   // 7.4 m
  // Crossed the line between two steps (0.5 m below it now, above it before): on the line.
  EXPECT_TRUE(bugShouldLeave(Vec2(4, -0.5), Vec2(10, 0), m, -1, 1, true, p));
  EXPECT_FALSE(bugShouldLeave(Vec2(4, -0.5), Vec2(10, 0), m, -1, -1, true, p));
}

TEST(BugLeave, MlineDistanceIsToTheSegment) {
  EXPECT_NEAR(bugMlineDistance(Vec2(4, 3), Vec2(0, 0), Vec2(10, 0)), 3.0, 1e-12);
  EXPECT_NEAR(bugMlineDistance(Vec2(-3, 4), Vec2(0, 0), Vec2(10, 0)), 5.0, 1e-12);  // behind the start
}

// A wall 0.7 m ahead (surface gap 0.45, follow gap 0.6): following starts here (the hit point);
// turning left the tangent is (0, 1), and the gap error −0.15 pulls away by 2·0.15:
// direction (−0.3, 1) at 2 m/s; from rest the tracking force is that over τ = 0.3 s.
TEST(BugStep, HitStartsFollowingOnTheLeft) {
  std::vector<ObstacleReading> hits = {{Vec2(0.7, 0.0), 0.7, 0}};
  Perception pc;
  pc.target = Vec2(10, 0);
  pc.obstacles = {hits.data(), hits.size()};
  BugMemory m;
  const BugParams p;
  const BugOutcome o = bugStep(pc, m, p);
  EXPECT_TRUE(m.following);
  EXPECT_NEAR(m.hit_goal_distance, 10.0, 1e-12);
  const Vec2 dir = Vec2(-0.3, 1.0).normalized() * 2.0;
  EXPECT_NEAR(o.force.x(), dir.x() / 0.3, 1e-9);
  EXPECT_NEAR(o.force.y(), dir.y() / 0.3, 1e-9);
}

// Nothing in the way: straight to the target at cruise speed.
TEST(BugStep, FreeWayGoesStraight) {
  Perception pc;
  pc.target = Vec2(10, 0);
  BugMemory m;
  const BugOutcome o = bugStep(pc, m, BugParams{});
  EXPECT_FALSE(m.following);
  EXPECT_NEAR(o.force.x(), 2.0 / 0.3, 1e-9);
  EXPECT_NEAR(o.force.y(), 0.0, 1e-12);
}

// A wall 0.32 m ahead (gap 0.07 m) and a force of 100 m/s² towards it from rest: after the guard
// the velocity towards it after one step is (0.07 − 0.02)/(2·0.03) = 0.8333 m/s; sideways untouched.
TEST(BugWallGuard, NeverClosesMoreThanHalfTheGapInOneStep) {
  std::vector<ObstacleReading> hits = {{Vec2(0.32, 0.0), 0.32, 0}};
  Perception pc;
  pc.obstacles = {hits.data(), hits.size()};
  const Vec2 f = bugWallGuard(pc, Vec2(100.0, 5.0));
  EXPECT_NEAR(f.x() * pc.dt, 0.05 / 0.06, 1e-12);
  EXPECT_NEAR(f.y(), 5.0, 1e-12);
  const Vec2 away = bugWallGuard(pc, Vec2(-3.0, 0.0));
  EXPECT_EQ(away, Vec2(-3.0, 0.0));
}
