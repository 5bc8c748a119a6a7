#include "swarmnav/control/make_way.hpp"

#include <cmath>

namespace swarmnav {
namespace {

/// A neighbour `length` from the target may still be coming, as far as a robot `own` from it can
/// tell: it is outside the goal disc and more than 0.5 m farther out.
bool fartherOut(const Perception& p, double own, double length) { return length > own + 0.5 && length > p.goal_radius; }

}  // namespace

Vec2 laneYield(const Perception& p, double lane) {
  Vec2 aside = Vec2::Zero();
  if (lane <= 0) return aside;
  const double own = (p.target - p.position).norm();
  for (const auto& nb : p.neighbours) {
    const Vec2 qj = p.position + nb.offset;
    const Vec2 seg = p.target - qj;
    const double length = seg.norm();
    if (!fartherOut(p, own, length)) continue;
    const Vec2 u = seg / length;
    const Vec2 rel = -nb.offset;  // this robot seen from the neighbour
    const double s = rel.dot(u);
    // The coming robot needs the way up to its goal's rim, not to the centre.
    if (s <= 0 || s >= length - p.goal_radius + 1.0) continue;
    const Vec2 perp = rel - s * u;
    const double dist = perp.norm();
    if (dist >= lane) continue;
    const Vec2 out = dist > 1e-6 ? Vec2(perp / dist) : leftOf(u);  // dead on the line: a fixed side
    aside += (1.0 - dist / lane) * out;
  }
  return aside;
}

bool nobodyComing(const Perception& p) {
  const double own = (p.target - p.position).norm();
  for (const auto& nb : p.neighbours) {
    const Vec2 to_target = p.target - (p.position + nb.offset);
    const double length = to_target.norm();
    if (!fartherOut(p, own, length)) continue;
    if ((p.velocity + nb.relative_velocity).dot(to_target) > 0.1 * length) return false;
  }
  return true;
}

Vec2 keepRight(const Perception& p, const Vec2& heading, double keep_right, double lane) {
  if (keep_right <= 0) return heading;
  for (const auto& nb : p.neighbours) {
    const double ahead = nb.offset.dot(heading);
    if (ahead <= 0 || std::abs(cross(heading, nb.offset)) >= lane) continue;
    const Vec2 v = p.velocity + nb.relative_velocity;
    if (v.dot(heading) < -0.2) return (heading - keep_right * leftOf(heading)).normalized();
  }
  return heading;
}

}  // namespace swarmnav
