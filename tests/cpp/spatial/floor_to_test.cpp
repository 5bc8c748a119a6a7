// floorTo against std::floor: cell lookups must find the same cell as the cast of floor did.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "support/rng.hpp"
#include "swarmnav/floor_to.hpp"

namespace swarmnav {
namespace {

template <class I>
void expectLikeFloor(double v) {
  ASSERT_EQ(floorTo<I>(v), static_cast<I>(std::floor(v))) << "v = " << v;
}

TEST(FloorTo, IntegersAndTheirNeighbours) {
  for (int k = -1000; k <= 1000; ++k) {
    const double v = k;
    for (const double w : {v, std::nextafter(v, -1e9), std::nextafter(v, 1e9), v + 0.5, v - 0.5}) {
      expectLikeFloor<int>(w);
      expectLikeFloor<std::int64_t>(w);
    }
  }
  EXPECT_EQ(floorTo<int>(-0.0), 0);
  EXPECT_EQ(floorTo<int>(-1e-300), -1);
  EXPECT_EQ(floorTo<int>(1e-300), 0);
  EXPECT_EQ(floorTo<std::int64_t>(-0.25), -1);
}

TEST(FloorTo, CellsOfPositionsAsTheGridsForm) {
  // v · (1 / cell) for cells of 0.5 m (a power of two, the sensed map's default) and 4 m, and a
  // cell that is not a power of two, at positions near cell borders, near zero and far out.
  test_support::Rng rng{7};
  auto next = [&] { return rng.uniform(0.0, 1.0); };
  for (const double cell : {0.5, 4.0, 3.7}) {
    const double inv = 1.0 / cell;
    for (int trial = 0; trial < 20000; ++trial) {
      const double scale = std::pow(10.0, 6 * next() - 2);  // 0.01 m .. 10,000 km
      const double v = (next() - 0.5) * 2 * scale;
      const double border = std::round(v * inv) * cell;  // a cell border near v
      for (const double p : {v, border, std::nextafter(border, -1e300), std::nextafter(border, 1e300)}) {
        expectLikeFloor<int>(p * inv);
        expectLikeFloor<std::int64_t>(p * inv);
      }
    }
  }
}

TEST(FloorTo, LargeMagnitudesAndTheEndsOfTheRange) {
  for (const double v : {0x1.0p52, -0x1.0p52, 0x1.0p52 + 1, -0x1.0p52 - 1, 0x1.0p53 + 2, -0x1.0p53 - 2,
                         0x1.0p52 - 0.5, -0x1.0p52 + 0.5, 0x1.0p62, -0x1.0p62, -0x1.0p63})
    expectLikeFloor<std::int64_t>(v);
  for (const double v : {2147483647.0, 2147483646.5, -2147483648.0, -2147483647.5, 1e9 + 0.25, -1e9 - 0.25})
    expectLikeFloor<int>(v);
}

}  // namespace
}  // namespace swarmnav
