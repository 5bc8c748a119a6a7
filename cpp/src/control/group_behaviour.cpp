#include "swarmnav/control/behaviours.hpp"

namespace swarmnav {

Vec2 groupForce(Span<NeighbourReading> neighbours, const PhiShape& shape, double d_formation, double c1,
                GroupLaw law) {
  Vec2 u(0.0, 0.0);
  const PhiCurve phi(shape);
  for (const NeighbourReading& nb : neighbours) {
    if (nb.distance <= 0.0) continue;
    const Vec2 towards = nb.offset / nb.distance;  // n̂_ij, from i towards j
    const double n = nb.distance - d_formation;
    double magnitude = 0.0;
    switch (law) {
      case GroupLaw::Signed: magnitude = n > 0 ? phi(n) : (n < 0 ? -phi(n) : 0.0); break;
      case GroupLaw::Derivative: magnitude = phiDerivative(n, shape); break;
      case GroupLaw::Literal: magnitude = phi(n); break;
    }
    u += magnitude * towards + c1 * nb.relative_velocity;
  }
  return u;
}

}  // namespace swarmnav
