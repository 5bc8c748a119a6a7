// φ of eq. 4 and its derivative (SPEC 4.2). Expected values are worked out by hand:
//   φ(n) = (a+b)/2·(√(1+(n+c)²) − √(1+c²)) + (a−b)/2·n, a = 3, b = 45 → 24·(…) − 21·n
//   √(1+c²) = √4.265249 = 2.0652479 for c = 1.807
//   φ(−2): n+c = −0.193, √1.037249 = 1.0184542 → 24·(−1.0467937) + 42 = 16.8770
//   φ(−1): n+c =  0.807, √1.651249 = 1.2850093 → 24·(−0.7802386) + 21 =  2.2743
// With the exact c = |a−b|/√(4ab) = 42/√540 = 1.8073922 the same sums give 16.8670 and 2.2720.
#include <gtest/gtest.h>

#include <cmath>

#include "swarmnav/control/behaviours.hpp"

using namespace swarmnav;

TEST(Phi, PaperShapeDefaults) {
  const PhiShape s;
  EXPECT_EQ(s.a, 3.0);
  EXPECT_EQ(s.b, 45.0);
  EXPECT_EQ(s.c, 1.807);
}

TEST(Phi, ZeroAtZeroAndFlatThere) {
  const PhiShape s{3.0, 45.0, 1.807};
  EXPECT_NEAR(phi(0.0, s), 0.0, 1e-12);
  // φ'(0) = 24·c/√(1+c²) − 21 = 24·1.807/2.0652479 − 21 = −0.00107: zero up to the rounding of c.
  EXPECT_LT(std::abs(phiDerivative(0.0, s)), 0.02);
  EXPECT_NEAR(phiDerivative(0.0, s), -0.00107, 1e-4);
  // With the exact c, φ'(0) vanishes.
  const PhiShape exact{3.0, 45.0, 42.0 / std::sqrt(540.0)};
  EXPECT_NEAR(phiDerivative(0.0, exact), 0.0, 1e-12);
}

TEST(Phi, HandValuesWithThePapersC) {
  const PhiShape s{3.0, 45.0, 1.807};
  EXPECT_NEAR(phi(-2.0, s), 16.877, 0.001);
  EXPECT_NEAR(phi(-1.0, s), 2.2743, 0.001);
}

TEST(Phi, HandValuesWithTheExactC) {
  const PhiShape s{3.0, 45.0, 42.0 / std::sqrt(540.0)};
  EXPECT_NEAR(phi(-2.0, s), 16.867, 0.001);
  EXPECT_NEAR(phi(-1.0, s), 2.272, 0.001);
}

// With the exact c, φ'(0) = 0 and φ'' = (a+b)/2·(1+(n+c)²)^(−3/2) > 0: φ is convex with its minimum
// 0 at n = 0, so φ > 0 on both sides (the literal reading always attracts).
TEST(Phi, NonNegativeOnBothSides) {
  const PhiShape s{3.0, 45.0, 42.0 / std::sqrt(540.0)};
  for (double n = -4.0; n <= 4.0; n += 0.25)
    if (std::abs(n) > 1e-9) {
      EXPECT_GT(phi(n, s), 0.0) << "n = " << n;
    }
}

TEST(Phi, DerivativeMatchesCentralDifferences) {
  const PhiShape shapes[] = {{3.0, 45.0, 1.807}, {0.0, 150.0, 0.5}, {1.0, 2.0, -0.3}};
  const double h = 1e-5;
  for (const auto& s : shapes)
    for (double n = -4.0; n <= 4.0; n += 0.37) {
      const double numeric = (phi(n + h, s) - phi(n - h, s)) / (2 * h);
      EXPECT_NEAR(phiDerivative(n, s), numeric, 1e-6) << "n = " << n << " a = " << s.a;
    }
}

// Obstacle shape (a = 0, b = 150, c = 0.5): (a+b)/2 = 75, (a−b)/2 = −75.
// φ(−0.95) = 75·(√(1+0.45²) − √1.25) + 71.25 = 75·(1.0965856 − 1.1180340) + 71.25 = 69.641
TEST(Phi, ObstacleShapeAtContact) {
  const PhiShape s{0.0, 150.0, 0.5};
  EXPECT_NEAR(phi(0.25 - 1.2, s), 69.641, 0.001);
  EXPECT_NEAR(phi(0.0, s), 0.0, 1e-12);
}
