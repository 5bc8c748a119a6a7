#pragma once
/// @file vec2.hpp
/// The engine's 2-D vector and a small read-only span (C++17 has no std::span).
#include <Eigen/Core>
#include <cmath>
#include <cstddef>

namespace swarmnav {

/// A 2-D vector in metres (positions), m/s (velocities) or m/s² (forces on a unit mass).
using Vec2 = Eigen::Vector2d;

/// A read-only view of `size` contiguous elements owned by someone else.
template <class T>
struct Span {
  const T* data = nullptr;
  std::size_t size = 0;
  const T* begin() const { return data; }
  const T* end() const { return data + size; }
  const T& operator[](std::size_t i) const { return data[i]; }
  bool empty() const { return size == 0; }
};

/// The vector rotated by +90° (counter-clockwise): "left" of v.
inline Vec2 leftOf(const Vec2& v) { return Vec2(-v.y(), v.x()); }

/// z-component of the 2-D cross product a × b (positive when b is left of a).
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// v with its norm clamped to at most `limit` (the zero vector stays zero).
inline Vec2 clampNorm(const Vec2& v, double limit) {
  double n = v.norm();
  if (!std::isfinite(n)) n = std::hypot(v.x(), v.y());  // |v| > 1e154 overflows the plain norm
  return n > limit ? Vec2(v * (limit / n)) : v;
}

}  // namespace swarmnav
