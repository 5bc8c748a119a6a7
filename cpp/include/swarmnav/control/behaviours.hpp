#pragma once
/// @file behaviours.hpp
/// The paper's target and group force laws as small pure functions (paper 2.1–2.2, SPEC 4.1–4.2).
#include <cmath>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Shape parameters of φ (eq. 4).
struct PhiShape {
  double a = 3.0, b = 45.0, c = 1.807;
};

/// How eq. 3 turns φ into a force on the neighbour distance (SPEC section 4.2).
enum class GroupLaw : int {
  Signed = 0,      ///< sign(n)·φ(n): repulsive inside d_formation, attractive outside (default)
  Derivative = 1,  ///< φ'(n): Olfati-Saber's action function
  Literal = 2      ///< φ(n) as printed: always attractive
};

/// φ(n) = (a+b)/2·(√(1+(n+c)²) − √(1+c²)) + (a−b)/2·n   (eq. 4)
double phi(double n, const PhiShape& s);

/// φ of one shape with its constants worked out once, for loops over many n: the same numbers
/// as phi(n, shape), bit for bit (the same operations in the same order).
class PhiCurve {
 public:
  explicit PhiCurve(const PhiShape& s)
      : half_sum_((s.a + s.b) / 2), half_difference_((s.a - s.b) / 2), c_(s.c), root_c_(std::sqrt(1 + s.c * s.c)) {}
  double operator()(double n) const {
    return half_sum_ * (std::sqrt(1 + (n + c_) * (n + c_)) - root_c_) + half_difference_ * n;
  }

 private:
  double half_sum_, half_difference_, c_, root_c_;
};
/// dφ/dn, Olfati-Saber's action function.
double phiDerivative(double n, const PhiShape& s);

/// sat(q_target − q, u_max): the offset to the target with its norm clamped   (eq. 2)
Vec2 targetForce(const Vec2& position, const Vec2& target, double u_max);

/// For an arrived robot (its target term): a push away from the target while closer than
/// `clear_radius` (u_max at the target down to 0), nothing up to `clear_radius + band`, and
/// beyond that a gentle pull back (1 m/s² per metre, at most u_max), so that arrived robots make
/// room for the others without drifting off.
Vec2 makeRoomForce(const Vec2& position, const Vec2& target, double clear_radius, double band, double u_max);

/// Σ_j [ law(‖q_j − q_i‖ − d_formation)·n̂_ij + c1·(p_j − p_i) ] over the perceived neighbours   (eq. 3)
Vec2 groupForce(Span<NeighbourReading> neighbours, const PhiShape& shape, double d_formation, double c1,
                GroupLaw law);

}  // namespace swarmnav
