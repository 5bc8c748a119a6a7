// Social force model: each term against the formula worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmnav/control/social_force.hpp"

using namespace swarmnav;

namespace {
/// The numbers the hand calculations below use (not necessarily the defaults).
SocialForceParams handParams() {
  SocialForceParams p;
  p.robot_strength = 10.0;
  p.robot_range = 0.3;
  p.wall_strength = 10.0;
  p.wall_range = 0.2;
  p.anisotropy = 0.5;
  p.desired_speed = 2.0;
  p.relaxation_time = 0.5;
  p.arrive_time = 1.0;
  p.body_stiffness = 1500.0;
  p.friction_stiffness = 3000.0;
  return p;
}
}  // namespace

// A neighbour 1 m to the right, r_ij = 0.5, A = 10, B = 0.3, isotropic:
// f = 10·exp((0.5 − 1)/0.3) = 1.888756 m/s², pointing away from it.
TEST(SocialForce, ExponentialRepulsionByHand) {
  SocialForceParams p = handParams();
  const Vec2 f = socialRobotForce(Vec2(1, 0), Vec2(0, 0), 0.5, Vec2(0, 0), p);
  EXPECT_NEAR(f.x(), -10.0 * std::exp(-0.5 / 0.3), 1e-12);
  EXPECT_NEAR(f.x(), -1.888756, 1e-6);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
}

// Anisotropy λ = 0.5: full weight for a neighbour ahead, λ for one behind.
TEST(SocialForce, AnisotropyWeighsWhatIsAhead) {
  SocialForceParams p = handParams();
  const Vec2 ahead = socialRobotForce(Vec2(1, 0), Vec2(0, 0), 0.5, Vec2(1, 0), p);
  const Vec2 behind = socialRobotForce(Vec2(1, 0), Vec2(0, 0), 0.5, Vec2(-1, 0), p);
  EXPECT_NEAR(ahead.x(), -1.888756, 1e-6);
  EXPECT_NEAR(behind.x(), -0.5 * 1.888756, 1e-6);
}

// Overlap 0.1 m with the neighbour sliding past at (0, 1) m/s, body terms on:
// n = (−1, 0), t = (0, −1), Δv·t = −1; body k·0.1·n = (−150, 0); friction κ·0.1·(−1)·t = (0, 300);
// exponential 10·exp(0.1/0.3) = 13.956124.
TEST(SocialForce, BodyAndSlidingFrictionByHand) {
  SocialForceParams p = handParams();
  p.body_force = true;
  const Vec2 f = socialRobotForce(Vec2(0.4, 0), Vec2(0, 1), 0.5, Vec2(0, 0), p);
  EXPECT_NEAR(f.x(), -150.0 - 13.956124, 1e-5);
  EXPECT_NEAR(f.y(), 300.0, 1e-9);
}

// A wall point 0.45 m below a robot of radius 0.25: 10·exp((0.25 − 0.45)/0.2) = 3.678794 upwards.
TEST(SocialForce, WallRepulsionByHand) {
  SocialForceParams p = handParams();
  const Vec2 f = socialWallForce(Vec2(0, -0.45), Vec2(1, 0), 0.25, p);
  EXPECT_NEAR(f.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.y(), 10.0 * std::exp(-1.0), 1e-12);
}

// Standing still 10 m from the target: desired (2, 0), driving (2 − 0)/0.5 = 4 m/s².
// A wall seen by three neighbouring rays counts once (its nearest hit).
TEST(SocialForce, DrivingTermAndOneForcePerWall) {
  std::vector<ObstacleReading> hits = {{Vec2(0.1, -0.62), std::hypot(0.1, -0.62), 23},
                                       {Vec2(0.0, -0.6), 0.6, 24},
                                       {Vec2(-0.1, -0.62), std::hypot(0.1, 0.62), 25}};
  Perception pc;
  pc.target = Vec2(10, 0);
  pc.obstacles = {hits.data(), hits.size()};
  SocialForceParams p = handParams();
  std::vector<ObstacleReading> walls;
  const SocialForceTerms t = socialForce(pc, p, walls);
  EXPECT_NEAR(t.driving.x(), 4.0, 1e-12);
  EXPECT_NEAR(t.driving.y(), 0.0, 1e-12);
  ASSERT_EQ(walls.size(), 1u);
  EXPECT_NEAR(t.walls.y(), 10.0 * std::exp((0.25 - 0.6) / 0.2), 1e-12);
}
