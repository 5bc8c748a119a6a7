#pragma once
/// @file floor_to.hpp
/// floor(v) as an integer without a call: x86-64's baseline (SSE2) has no rounding instruction,
/// so std::floor is a call into libm, and the cell lookups of the grids and maps make several a
/// robot-step (each spilling the caller's live registers).
#include <limits>

namespace swarmnav {

/// static_cast<I>(std::floor(v)) for every v whose floor fits I: the truncation towards zero,
/// one less when that rounded up (a negative non-integer). Exact: a double beyond 2^53 is an
/// integer, so then v equals its truncation and the comparison is false. NaN and values out of
/// range give the conversion's answer unchanged (x86-64: the minimum), as the cast of floor does.
template <class I>
inline I floorTo(double v) {
  const I t = static_cast<I>(v);
  return t - static_cast<I>(v < static_cast<double>(t) && t != std::numeric_limits<I>::min());
}

}  // namespace swarmnav
