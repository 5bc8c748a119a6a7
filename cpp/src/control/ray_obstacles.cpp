// Grouping a ray ring's hits into obstacles, and the free-path test on them.
#include "swarmnav/control/ray_obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace swarmnav {

void nearestHitPerObstacle(Span<ObstacleReading> readings, int rays, double join_gap,
                           std::vector<ObstacleReading>& out) {
  out.clear();
  const std::size_t n = readings.size;
  if (n == 0) return;
  auto joined = [&](const ObstacleReading& a, const ObstacleReading& b) {
    const int step = (b.ray - a.ray + rays) % rays;
    return step == 1 && (b.offset - a.offset).norm() < join_gap;
  };
  // Start at a reading that does not continue its predecessor, so no run is split by the wrap.
  std::size_t first = 0;
  while (first < n && joined(readings[(first + n - 1) % n], readings[first])) ++first;
  if (first == n) {  // one obstacle all the way round
    std::size_t best = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (readings[k].distance < readings[best].distance) best = k;
    out.push_back(readings[best]);
    return;
  }
  std::size_t best = first;
  for (std::size_t m = 1; m <= n; ++m) {
    const std::size_t k = (first + m) % n;
    const std::size_t prev = (first + m - 1) % n;
    if (m == n || !joined(readings[prev], readings[k])) {
      out.push_back(readings[best]);
      best = k;
    } else if (readings[k].distance < readings[best].distance) {
      best = k;
    }
  }
}

bool pathBlocked(Span<ObstacleReading> readings, const Vec2& direction, double distance, double half_width) {
  for (const ObstacleReading& h : readings) {
    const double ahead = h.offset.dot(direction);
    if (ahead <= 0.0) continue;
    const double side = std::fabs(cross(direction, h.offset));
    if (side < half_width && ahead - std::sqrt(std::max(0.0, half_width * half_width - side * side)) < distance)
      return true;
  }
  return false;
}

}  // namespace swarmnav
