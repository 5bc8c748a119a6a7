// Actuation (lag, acceleration limit, velocity noise) and the unicycle mapping, each against its
// equation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/actuation.hpp"

using namespace swarmnav;

TEST(Actuation, OffIsThePapersClampedEuler) {
  const ActuationDef m;
  EXPECT_EQ(actuate(m, nullptr, Vec2(1, 0), Vec2(0, 100), 0.03, 2.0), clampNorm(Vec2(1, 3), 2.0));
  EXPECT_EQ(actuate(m, nullptr, Vec2(0.5, 0), Vec2(1, 1), 0.03, 2.0), Vec2(0.53, 0.03));
}

// A constant command from rest through a lag τ: v(n·dt) = v_c·(1 − e^(−n·dt/τ)) (exact discretisation).
TEST(Actuation, LagIsFirstOrder) {
  ActuationDef m;
  m.lag = 0.5;
  const double dt = 0.03, vmax = 2.0;
  Vec2 p(0, 0);
  // u that asks for v_c = (1, 0) from any p: u = (v_c − p)/dt.
  for (int k = 1; k <= 100; ++k) {
    p = actuate(m, nullptr, p, (Vec2(1, 0) - p) / dt, dt, vmax);
    ASSERT_NEAR(p.x(), 1 - std::exp(-k * dt / m.lag), 1e-12) << k;
    ASSERT_EQ(p.y(), 0.0);
  }
}

TEST(Actuation, MaxAccelerationLimitsTheChangePerStep) {
  ActuationDef m;
  m.max_acceleration = 2.0;
  const double dt = 0.05;
  Vec2 p(0, 0);
  int steps = 0;
  while ((p - Vec2(0, 1.5)).norm() > 1e-12 && steps < 100) {
    const Vec2 next = actuate(m, nullptr, p, Vec2(0, 1e3), dt, 1.5);
    ASSERT_LE((next - p).norm(), 2.0 * dt + 1e-12);
    p = next, ++steps;
  }
  EXPECT_EQ(steps, 15);  // 1.5 m/s at 2 m/s² is 0.75 s = 15 steps of 0.05 s
}

TEST(Actuation, VelocityNoiseHasTheAskedSigma) {
  ActuationDef m;
  m.velocity_noise = 0.1;
  double s = 0, s2 = 0;
  const int n = 100000;
  for (int t = 0; t < n; ++t) {
    const RobotDraws d(3, 1, t);
    const double e = actuate(m, &d, Vec2(0.5, 0), Vec2(0, 0), 0.03, 2.0).x() - 0.5;
    s += e, s2 += e * e;
  }
  EXPECT_NEAR(s / n, 0.0, 4 * 0.1 / std::sqrt(double(n)));
  EXPECT_NEAR(std::sqrt(s2 / n), 0.1, 0.002);
}

TEST(Unicycle, CommandAlongTheHeadingIsStraight) {
  KinematicsDef k;
  k.kind = Kinematics::Unicycle;
  const UnicycleCommand c = unicycleCommand(k, Vec2(0, 1.2), M_PI / 2, 0.25, 2.0);
  EXPECT_NEAR(c.v, 1.2, 1e-12);
  EXPECT_NEAR(c.omega, 0.0, 1e-12);
}

// Feedback linearisation about the point ℓ ahead: a command w to the left of the heading gives
// ω = |w|/ℓ (here within the limit), straight behind gives v = −|w|.
TEST(Unicycle, SidewaysCommandTurnsAtSpeedOverLookahead) {
  KinematicsDef k;
  k.kind = Kinematics::Unicycle;
  k.max_angular_speed = 10;
  k.lookahead = 0.5;
  const UnicycleCommand c = unicycleCommand(k, Vec2(-1, 0), -M_PI / 2, 0.25, 2.0);
  // heading −90° (pointing −y); (−1, 0) is to its right: ω = −1/0.5.
  EXPECT_NEAR(c.v, 0.0, 1e-12);
  EXPECT_NEAR(c.omega, -2.0, 1e-12);
  const UnicycleCommand back = unicycleCommand(k, Vec2(-1, 0), 0.0, 0.25, 2.0);
  EXPECT_NEAR(back.v, -1.0, 1e-12);
  k.max_angular_speed = 1.5;
  EXPECT_NEAR(unicycleCommand(k, Vec2(0, 1), 0.0, 0.25, 2.0).omega, 1.5, 1e-12);
}

TEST(Unicycle, WheelBaseKeepsBothWheelsWithinMaxSpeedAndTheCurvature) {
  KinematicsDef k;
  k.kind = Kinematics::Unicycle;
  k.wheel_base = 0.4;
  k.max_angular_speed = 20;
  k.lookahead = 0.25;
  const UnicycleCommand c = unicycleCommand(k, Vec2(1.5, 1.0), 0.0, 0.25, 2.0);
  // Unlimited: v = 1.5, ω = 1/0.25 = 4; wheels 1.5 ± 0.8 → 2.3 > 2: both scaled by 2/2.3.
  EXPECT_NEAR(c.v, 1.5 * 2 / 2.3, 1e-12);
  EXPECT_NEAR(c.omega, 4 * 2 / 2.3, 1e-12);
  EXPECT_NEAR(std::abs(c.v) + std::abs(c.omega) * 0.2, 2.0, 1e-12);
}

// Random commands over many steps: the velocity is always along the heading (no sideways
// velocity), the turn per step never exceeds ω_max·dt, and the heading stays wrapped.
TEST(Unicycle, NeverMovesSideways) {
  KinematicsDef k;
  k.kind = Kinematics::Unicycle;
  k.max_angular_speed = 3.0;
  const double dt = 0.03;
  double heading = 0.3;
  for (int t = 0; t < 5000; ++t) {
    const auto z = RobotDraws(1, 1, t).normals(Stream::ActuationVelocity, 0);
    const UnicycleCommand c = unicycleCommand(k, Vec2(2 * z.z0, 2 * z.z1), heading, 0.25, 2.0);
    const UnicycleStep s = unicycleStep(c, heading, dt);
    const Vec2 h(std::cos(s.heading), std::sin(s.heading));
    ASSERT_NEAR(cross(h, s.velocity), 0.0, 1e-12);
    ASSERT_LE(std::abs(wrapAngle(s.heading - heading)), 3.0 * dt + 1e-12);
    ASSERT_GT(s.heading, -M_PI);
    ASSERT_LE(s.heading, M_PI);
    ASSERT_LE(s.velocity.norm(), 2.0 + 1e-12);
    heading = s.heading;
  }
}
