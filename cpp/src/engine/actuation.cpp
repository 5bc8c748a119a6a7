#include "engine/actuation.hpp"

#include <algorithm>
#include <cmath>

#include "swarmnav/actuator_response.hpp"

namespace swarmnav {

Vec2 actuate(const ActuationDef& m, const RobotDraws* draws, const Vec2& p, const Vec2& u, double dt, double vmax) {
  const Vec2 command = clampNorm(p + u * dt, vmax);
  if (!m.any()) return command;
  Vec2 v = laggedAndLimited(p, command, dt, m.lag, m.max_acceleration);  // the safety layer predicts this
  if (m.velocity_noise > 0 && draws) {
    const auto z = draws->normals(Stream::ActuationVelocity, 0);
    v += m.velocity_noise * Vec2(z.z0, z.z1);
  }
  return clampNorm(v, vmax);
}

double wrapAngle(double a) {
  a = std::remainder(a, 2 * M_PI);  // [−π, π]
  return a <= -M_PI ? a + 2 * M_PI : a;
}

UnicycleCommand unicycleCommand(const KinematicsDef& k, const Vec2& w, double heading, double radius, double vmax) {
  const double ell = k.lookahead > 0 ? k.lookahead : radius;
  const Vec2 h(std::cos(heading), std::sin(heading));
  UnicycleCommand c{w.dot(h), cross(h, w) / ell};
  c.omega = std::clamp(c.omega, -k.max_angular_speed, k.max_angular_speed);
  c.v = std::clamp(c.v, -vmax, vmax);
  if (k.wheel_base > 0) {
    const double wheel = std::abs(c.v) + std::abs(c.omega) * k.wheel_base / 2;  // the faster wheel
    if (wheel > vmax) {
      const double s = vmax / wheel;
      c.v *= s;
      c.omega *= s;
    }
  }
  return c;
}

UnicycleStep unicycleStep(const UnicycleCommand& c, double heading, double dt) {
  const double th = wrapAngle(heading + c.omega * dt);
  return {th, Vec2(c.v * std::cos(th), c.v * std::sin(th))};
}

}  // namespace swarmnav
