#include <gtest/gtest.h>
#include "swarmnav/behaviours.hpp"
using namespace swarmnav;
TEST(Phi, ZeroAtZero) { EXPECT_NEAR(phi(0.0, PhiShape{}), 0.0, 1e-12); }
