// The counter-based generator: known answers, the statistics of its uniforms and normals, and
// that a draw depends on its key alone.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "engine/counter_rng.hpp"

using namespace swarmnav;

// Known answers: the first from Random123's kat_vectors (philox4x64-10, all-zero counter and key);
// the others are numpy.random.Philox(counter=c, key=k).random_raw(4), which encrypts c + 1.
TEST(CounterRng, Philox4x64MatchesRandom123AndNumpy) {
  auto a = philox4x64({0, 0, 0, 0}, {0, 0});
  EXPECT_EQ(a[0], 0x16554d9eca36314cULL);
  EXPECT_EQ(a[1], 0xdb20fe9d672d0fdcULL);
  EXPECT_EQ(a[2], 0xd7e772cee186176bULL);
  EXPECT_EQ(a[3], 0x7e68b68aec7ba23bULL);
  auto b = philox4x64({1, 0, 0, 0}, {0, 0});
  EXPECT_EQ(b[0], 0x02f4ba6408e4d89bULL);
  EXPECT_EQ(b[3], 0x907d7a052fd5b4dcULL);
  auto c = philox4x64({5, 7, 11, 13}, {42, 99});
  EXPECT_EQ(c[0], 0x74a088bf7b5f0882ULL);
  EXPECT_EQ(c[1], 0x460d2d8490499efdULL);
  EXPECT_EQ(c[2], 0x06ba814893aab5c9ULL);
  EXPECT_EQ(c[3], 0xe28da0f73a4868d5ULL);
}

TEST(CounterRng, ADrawIsAFunctionOfItsKeyAlone) {
  const RobotDraws d(7, 3, 100);
  const auto first = d.words(Stream::RayRange, 5);
  (void)RobotDraws(7, 4, 100).words(Stream::RayRange, 5);  // other draws in between change nothing
  EXPECT_EQ(first, RobotDraws(7, 3, 100).words(Stream::RayRange, 5));
  // Each part of the key matters.
  std::set<std::uint64_t> seen = {first[0], RobotDraws(8, 3, 100).words(Stream::RayRange, 5)[0],
                                  RobotDraws(7, 4, 100).words(Stream::RayRange, 5)[0],
                                  RobotDraws(7, 3, 101).words(Stream::RayRange, 5)[0],
                                  RobotDraws(7, 3, 100).words(Stream::RayDropout, 5)[0],
                                  RobotDraws(7, 3, 100).words(Stream::RayRange, 6)[0]};
  EXPECT_EQ(seen.size(), 6u);
}

// Uniform on [0, 1): mean 1/2, variance 1/12; a Kolmogorov–Smirnov distance far below the 0.1 %
// critical value 1.95/√n; neighbouring counters uncorrelated.
TEST(CounterRng, UniformsAreUniform) {
  const int n = 100000;
  std::vector<double> u;
  u.reserve(n);
  double s = 0, s2 = 0, lag = 0;
  for (int k = 0; k < n; ++k) {
    const double x = RobotDraws(1, 2, k).uniforms(Stream::RayDropout, 0)[0];
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    if (!u.empty()) lag += (x - 0.5) * (u.back() - 0.5);
    u.push_back(x);
    s += x, s2 += x * x;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 0.01 / 12 * 2);
  EXPECT_NEAR(lag / (n - 1) * 12, 0.0, 4 / std::sqrt(double(n)));
  std::sort(u.begin(), u.end());
  double ks = 0;
  for (int k = 0; k < n; ++k) ks = std::max({ks, std::abs(u[k] - double(k) / n), std::abs(u[k] - double(k + 1) / n)});
  EXPECT_LT(ks, 1.95 / std::sqrt(double(n)));
}

// Box–Muller normals: mean 0, σ 1 within 2 %, the fraction within one σ 0.6827, the pair uncorrelated.
TEST(CounterRng, NormalsAreStandardNormal) {
  const int n = 100000;
  double s = 0, s2 = 0, cross = 0;
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const auto z = RobotDraws(9, k, 3).normals(Stream::NeighbourPosition, 1);
    s += z.z0 + z.z1, s2 += z.z0 * z.z0 + z.z1 * z.z1, cross += z.z0 * z.z1;
    inside += (std::abs(z.z0) < 1) + (std::abs(z.z1) < 1);
  }
  const double m = 2.0 * n;
  EXPECT_NEAR(s / m, 0.0, 4 / std::sqrt(m));
  EXPECT_NEAR(std::sqrt(s2 / m), 1.0, 0.02);
  EXPECT_NEAR(cross / n, 0.0, 4 / std::sqrt(double(n)));
  EXPECT_NEAR(inside / m, 0.682689, 4 * std::sqrt(0.68 * 0.32 / m));
}
