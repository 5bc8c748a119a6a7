#include <algorithm>
#include <cmath>

#include "swarmnav/control/behaviours.hpp"

namespace swarmnav {

double phi(double n, const PhiShape& s) { return PhiCurve(s)(n); }

double phiDerivative(double n, const PhiShape& s) {
  return (s.a + s.b) / 2 * (n + s.c) / std::sqrt(1 + (n + s.c) * (n + s.c)) + (s.a - s.b) / 2;
}

Vec2 targetForce(const Vec2& position, const Vec2& target, double u_max) {
  return clampNorm(target - position, u_max);
}

Vec2 makeRoomForce(const Vec2& position, const Vec2& target, double clear_radius, double band, double u_max) {
  const Vec2 away = position - target;
  const double d = away.norm();
  const Vec2 dir = d > 1e-9 ? Vec2(away / d) : Vec2(1.0, 0.0);  // at the very centre: any way out
  if (d < clear_radius) return dir * (u_max * (1.0 - d / clear_radius));
  if (d > clear_radius + band) return -dir * std::min(d - clear_radius - band, u_max);
  return Vec2::Zero();
}

}  // namespace swarmnav
