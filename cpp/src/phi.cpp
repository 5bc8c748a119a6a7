#include <cmath>

#include "swarmnav/behaviours.hpp"

namespace swarmnav {

double phi(double n, const PhiShape& s) {
  return (s.a + s.b) / 2 * (std::sqrt(1 + (n + s.c) * (n + s.c)) - std::sqrt(1 + s.c * s.c)) +
         (s.a - s.b) / 2 * n;
}

double phiDerivative(double n, const PhiShape& s) {
  return (s.a + s.b) / 2 * (n + s.c) / std::sqrt(1 + (n + s.c) * (n + s.c)) + (s.a - s.b) / 2;
}

Vec2 targetForce(const Vec2& position, const Vec2& target, double u_max) {
  return clampNorm(target - position, u_max);
}

}  // namespace swarmnav
