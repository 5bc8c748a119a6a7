// The sensor model's noise kinds, each measured against the statistics it was asked for, and the
// latency ring, which must return the state of step t − k exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "engine/sensor_model.hpp"
#include "engine/state_history.hpp"

using namespace swarmnav;

namespace {

std::vector<Vec2> ring(int rays) {
  std::vector<Vec2> d(rays);
  for (int k = 0; k < rays; ++k) d[k] = Vec2(std::cos(2 * M_PI * k / rays), std::sin(2 * M_PI * k / rays));
  return d;
}

struct Moments {
  double mean, sd;
  int n;
};
Moments moments(const std::vector<double>& x) {
  const double m = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double v = 0;
  for (double a : x) v += (a - m) * (a - m);
  return {m, std::sqrt(v / (x.size() - 1)), static_cast<int>(x.size())};
}

}  // namespace

// 1e5 noisy readings of one ray at 2 m: mean 2 m, σ = √(0.05² + (0.02·2)²) = 0.064 m, both within 2 %.
TEST(SensorModel, RayRangeNoiseHasTheAskedMeanAndSigma) {
  SensingDef m;
  m.ray_noise = 0.05;
  m.ray_noise_relative = 0.02;
  const auto dirs = ring(8);
  std::vector<ObstacleReading> rd, scratch;
  std::vector<double> got;
  for (int t = 0; t < 100000; ++t) {
    rd = {{dirs[3] * 2.0, 2.0, 3}};
    readRays(m, RobotDraws(5, 1, t), dirs.data(), 8, 4.0, rd, scratch);
    ASSERT_EQ(rd.size(), 1u);
    ASSERT_EQ(rd[0].ray, 3);
    ASSERT_NEAR((rd[0].offset - dirs[3] * rd[0].distance).norm(), 0.0, 1e-12);
    got.push_back(rd[0].distance);
  }
  const Moments mo = moments(got);
  const double sigma = std::hypot(0.05, 0.02 * 2.0);
  EXPECT_NEAR(mo.mean, 2.0, 0.02 * sigma);  // far tighter than 2 % of the mean
  EXPECT_NEAR(mo.sd, sigma, 0.02 * sigma);
}

TEST(SensorModel, NoisyRangeBeyondVisionIsNoHitAndNeverBelowTheFloor) {
  SensingDef m;
  m.ray_noise = 1.0;
  const auto dirs = ring(4);
  std::vector<ObstacleReading> rd, scratch;
  int lost = 0;
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    rd = {{dirs[0] * 3.5, 3.5, 0}};
    readRays(m, RobotDraws(1, 1, t), dirs.data(), 4, 4.0, rd, scratch);
    if (rd.empty()) {
      ++lost;
      continue;
    }
    ASSERT_GE(rd[0].distance, kMinRayRange);
    ASSERT_LE(rd[0].distance, 4.0);
  }
  // P(3.5 + N(0, 1) > 4) = 1 − Φ(0.5) = 0.3085.
  EXPECT_NEAR(double(lost) / n, 0.3085, 4 * std::sqrt(0.31 * 0.69 / n));
}

TEST(SensorModel, RayDropoutRemovesHitsWithTheAskedProbability) {
  SensingDef m;
  m.ray_dropout = 0.2;
  const auto dirs = ring(16);
  std::vector<ObstacleReading> rd, scratch;
  int kept = 0, total = 0;
  for (int t = 0; t < 10000; ++t) {
    rd.clear();
    for (int k = 0; k < 16; k += 2) rd.push_back({dirs[k] * 1.5, 1.5, k});
    readRays(m, RobotDraws(2, 9, t), dirs.data(), 16, 4.0, rd, scratch);
    total += 8;
    kept += static_cast<int>(rd.size());
    for (std::size_t a = 1; a < rd.size(); ++a) ASSERT_LT(rd[a - 1].ray, rd[a].ray);
    for (const auto& r : rd) ASSERT_EQ(r.distance, 1.5);  // no noise asked: ranges untouched
  }
  EXPECT_NEAR(1.0 - double(kept) / total, 0.2, 4 * std::sqrt(0.2 * 0.8 / total));
}

// Spurious short hits: probability p on every ray; on a hit ray at d uniform in [0, d) (mean d/2),
// on a ray with no hit uniform in [0, vision) (mean vision/2).
TEST(SensorModel, SpuriousShortReadingsHaveTheAskedRateAndRange) {
  SensingDef m;
  m.ray_spurious = 0.1;
  const auto dirs = ring(2);
  std::vector<ObstacleReading> rd, scratch;
  std::vector<double> on_hit, on_free;
  const int n = 100000;
  for (int t = 0; t < n; ++t) {
    rd = {{dirs[0] * 3.0, 3.0, 0}};  // ray 0 hits at 3 m, ray 1 sees nothing
    readRays(m, RobotDraws(3, 3, t), dirs.data(), 2, 4.0, rd, scratch);
    for (const auto& r : rd) {
      if (r.ray == 0 && r.distance != 3.0) on_hit.push_back(r.distance);
      if (r.ray == 1) on_free.push_back(r.distance);
    }
    ASSERT_TRUE(std::is_sorted(rd.begin(), rd.end(), [](auto& a, auto& b) { return a.ray < b.ray; }));
  }
  EXPECT_NEAR(double(on_hit.size()) / n, 0.1, 4 * std::sqrt(0.09 / n));
  EXPECT_NEAR(double(on_free.size()) / n, 0.1, 4 * std::sqrt(0.09 / n));
  EXPECT_NEAR(moments(on_hit).mean, 1.5, 4 * 3.0 / std::sqrt(12.0 * on_hit.size()));
  EXPECT_NEAR(moments(on_free).mean, 2.0, 4 * 4.0 / std::sqrt(12.0 * on_free.size()));
  EXPECT_NEAR(moments(on_free).sd, 4.0 / std::sqrt(12.0), 0.02 * 4.0 / std::sqrt(12.0));
}

TEST(SensorModel, NeighbourNoiseHasTheAskedSigmaPerAxis) {
  SensingDef m;
  m.neighbour_position_noise = 0.1;
  m.neighbour_velocity_noise = 0.3;
  std::vector<double> dx, dy, dvx, dvy, dist;
  for (int t = 0; t < 100000; ++t) {
    std::vector<NeighbourReading> nb = {{Vec2(2.0, 1.0), Vec2(0.5, -0.5), std::sqrt(5.0)}};
    std::vector<std::uint64_t> ids = {17};
    perceiveNeighbours(m, RobotDraws(4, 2, t), 0.0, nb, ids);
    ASSERT_EQ(nb.size(), 1u);
    dx.push_back(nb[0].offset.x() - 2.0), dy.push_back(nb[0].offset.y() - 1.0);
    dvx.push_back(nb[0].relative_velocity.x() - 0.5), dvy.push_back(nb[0].relative_velocity.y() + 0.5);
    ASSERT_DOUBLE_EQ(nb[0].distance, nb[0].offset.norm());
  }
  for (auto* x : {&dx, &dy}) {
    EXPECT_NEAR(moments(*x).mean, 0.0, 4 * 0.1 / std::sqrt(1e5));
    EXPECT_NEAR(moments(*x).sd, 0.1, 0.002);
  }
  for (auto* x : {&dvx, &dvy}) {
    EXPECT_NEAR(moments(*x).mean, 0.0, 4 * 0.3 / std::sqrt(1e5));
    EXPECT_NEAR(moments(*x).sd, 0.3, 0.006);
  }
}

TEST(SensorModel, NeighbourMissHasTheAskedRateAndIsKeyedByIdentity) {
  SensingDef m;
  m.neighbour_miss = 0.3;
  int seen = 0;
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    std::vector<NeighbourReading> nb = {{Vec2(1, 0), Vec2(0, 0), 1.0}, {Vec2(0, 1), Vec2(0, 0), 1.0}};
    std::vector<std::uint64_t> ids = {4, 9};
    perceiveNeighbours(m, RobotDraws(6, 1, t), 0.0, nb, ids);
    seen += static_cast<int>(nb.size());
    // The same two neighbours listed the other way round: the same ones are missed.
    std::vector<NeighbourReading> nb2 = {{Vec2(0, 1), Vec2(0, 0), 1.0}, {Vec2(1, 0), Vec2(0, 0), 1.0}};
    std::vector<std::uint64_t> ids2 = {9, 4};
    perceiveNeighbours(m, RobotDraws(6, 1, t), 0.0, nb2, ids2);
    ASSERT_EQ(ids, ids2);
  }
  EXPECT_NEAR(1.0 - seen / (2.0 * n), 0.3, 4 * std::sqrt(0.21 / (2.0 * n)));
}

// A 120° field of view centred on a heading of 90°: bearings within ±60° are seen, the rest not.
TEST(SensorModel, FieldOfViewKeepsBearingsWithinHalfTheAngle) {
  const double heading = M_PI / 2;
  for (double deg = -180; deg < 180; deg += 5) {
    const double a = heading + deg * M_PI / 180;
    const Vec2 off = 2.0 * Vec2(std::cos(a), std::sin(a));
    const bool in = std::abs(deg) <= 60;
    if (std::abs(std::abs(deg) - 60) < 1e-9) continue;  // the edge itself: rounding decides
    EXPECT_EQ(inFieldOfView(off, heading, 120.0), in) << deg;
  }
  EXPECT_TRUE(inFieldOfView(Vec2(-1, 0), 0.0, 360.0));
  SensingDef m;
  m.field_of_view = 90;
  std::vector<NeighbourReading> nb = {{Vec2(-1, 0), Vec2(0, 0), 1}, {Vec2(1, 0.2), Vec2(0, 0), std::hypot(1, 0.2)}};
  std::vector<std::uint64_t> ids = {1, 2};
  perceiveNeighbours(m, RobotDraws(0, 0, 0), 0.0, nb, ids);
  ASSERT_EQ(ids, std::vector<std::uint64_t>{2});
}

TEST(SensorModel, NoisyNeighboursComeInCanonicalOrder) {
  SensingDef m;
  m.neighbour_position_noise = 0.5;
  std::vector<NeighbourReading> nb;
  std::vector<std::uint64_t> ids;
  for (int k = 0; k < 20; ++k) nb.push_back({Vec2(0.1 * k, 1.0), Vec2(0, 0), 1.0}), ids.push_back(100 + k);
  perceiveNeighbours(m, RobotDraws(1, 1, 1), 0.0, nb, ids);
  ASSERT_EQ(nb.size(), 20u);
  for (std::size_t k = 1; k < nb.size(); ++k) EXPECT_LE(nb[k - 1].offset.x(), nb[k].offset.x());
}

TEST(SensorModel, OwnStateNoiseAndDriftHaveTheAskedSigma) {
  SensingDef m;
  m.self_position_noise = 0.2;
  m.self_velocity_noise = 0.05;
  std::vector<double> px, vy;
  for (int t = 0; t < 100000; ++t) {
    const OwnBelief b = believeSelf(m, RobotDraws(8, 8, t), Vec2(1, 2), Vec2(3, 4), Vec2(0.5, 0));
    px.push_back(b.position.x() - 1.5), vy.push_back(b.velocity.y() - 4);
  }
  EXPECT_NEAR(moments(px).mean, 0.0, 4 * 0.2 / std::sqrt(1e5));
  EXPECT_NEAR(moments(px).sd, 0.2, 0.004);
  EXPECT_NEAR(moments(vy).sd, 0.05, 0.001);

  // Drift is a random walk: after n steps of dt the variance per axis is σ_d²·n·dt.
  SensingDef d;
  d.odometry_drift = 0.1;
  const int robots = 20000, steps = 50;
  const double dt = 0.03;
  std::vector<double> end;
  for (int r = 0; r < robots; ++r) {
    Vec2 drift(0, 0);
    for (int t = 0; t < steps; ++t) drift = driftAfterStep(d, RobotDraws(3, r, t), drift, dt);
    end.push_back(drift.x());
  }
  EXPECT_NEAR(moments(end).sd, 0.1 * std::sqrt(steps * dt), 0.02 * 0.1 * std::sqrt(steps * dt));
}

TEST(SensorModel, AnEmptyModelChangesNothing) {
  const SensingDef m;
  EXPECT_FALSE(m.any());
  const auto dirs = ring(8);
  std::vector<ObstacleReading> rd = {{dirs[1] * 1.25, 1.25, 1}}, scratch;
  readRays(m, RobotDraws(1, 1, 1), dirs.data(), 8, 4.0, rd, scratch);
  ASSERT_EQ(rd.size(), 1u);
  EXPECT_EQ(rd[0].distance, 1.25);
  const OwnBelief b = believeSelf(m, RobotDraws(1, 1, 1), Vec2(1, 2), Vec2(3, 4), Vec2(0, 0));
  EXPECT_EQ(b.position, Vec2(1, 2));
  EXPECT_EQ(b.velocity, Vec2(3, 4));
}

// Latency k: the history returns exactly the state pushed k steps before the newest; before the
// start it returns the start.
TEST(StateHistory, LatencyKReturnsTheStateOfStepTMinusK) {
  const int n = 3, depth = 5;
  auto state = [](int t, int j) { return Vec2(100.0 * t + j, -t - 0.5 * j); };
  std::vector<double> pos(2 * n), vel(2 * n);
  auto fill = [&](int t) {
    for (int j = 0; j < n; ++j) {
      pos[2 * j] = state(t, j).x(), pos[2 * j + 1] = state(t, j).y();
      vel[2 * j] = -state(t, j).x(), vel[2 * j + 1] = 2 * state(t, j).y();
    }
  };
  StateHistory h;
  fill(0);
  h.reset(n, depth, pos.data(), vel.data());
  for (int t = 0; t <= 20; ++t) {
    if (t > 0) fill(t), h.push(pos.data(), vel.data());
    for (int k = 0; k <= depth; ++k)
      for (int j = 0; j < n; ++j) {
        const int then = std::max(t - k, 0);
        ASSERT_EQ(h.position(k, j), state(then, j)) << t << " " << k;
        ASSERT_EQ(h.velocity(k, j), Vec2(-state(then, j).x(), 2 * state(then, j).y()));
      }
  }
}
