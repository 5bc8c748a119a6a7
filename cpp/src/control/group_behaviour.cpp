#include "swarmnav/control/behaviours.hpp"

namespace swarmnav {
namespace {

/// Σ_j magnitude(‖q_ij‖ − d) n̂_ij + c1 p_ij over the neighbours, with the law chosen once for the
/// whole sum rather than once a neighbour.
template <class Magnitude>
Vec2 sumOverNeighbours(Span<NeighbourReading> neighbours, double d_formation, double c1, Magnitude magnitude) {
  Vec2 u(0.0, 0.0);
  for (const NeighbourReading& nb : neighbours) {
    if (nb.distance <= 0.0) continue;
    const Vec2 towards = nb.offset / nb.distance;  // n̂_ij, from i towards j
    const double n = nb.distance - d_formation;
    u += magnitude(n) * towards + c1 * nb.relative_velocity;
  }
  return u;
}

}  // namespace

Vec2 groupForce(Span<NeighbourReading> neighbours, const PhiShape& shape, double d_formation, double c1,
                GroupLaw law) {
  const PhiCurve phi(shape);
  switch (law) {
    case GroupLaw::Signed:
      return sumOverNeighbours(neighbours, d_formation, c1,
                               [&](double n) { return n > 0 ? phi(n) : (n < 0 ? -phi(n) : 0.0); });
    case GroupLaw::Derivative:
      return sumOverNeighbours(neighbours, d_formation, c1, [&](double n) { return phiDerivative(n, shape); });
    case GroupLaw::Literal:
      return sumOverNeighbours(neighbours, d_formation, c1, [&](double n) { return phi(n); });
  }
  return sumOverNeighbours(neighbours, d_formation, c1, [](double) { return 0.0; });  // no law: as before, 0
}

}  // namespace swarmnav
