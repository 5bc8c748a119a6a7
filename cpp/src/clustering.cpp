#include "swarmnav/clustering.hpp"

#include <cmath>

namespace swarmnav {

double angleBetween(const Vec2& a, const Vec2& b) { return std::atan2(std::abs(cross(a, b)), a.dot(b)); }

void clusterObstacles(Span<ObstacleReading> readings, double threshold, ClusterAveraging averaging,
                      ClusterDistance distance, std::vector<VirtualObstacle>& out) {
  out.clear();
  for (const ObstacleReading& r : readings) out.push_back({r.offset, r.offset, r.distance, 1});
  // Repeatedly merge the closest adjacent pair (the ring wraps around) while it is below threshold.
  while (out.size() > 1) {
    const std::size_t m = out.size();
    std::size_t best = 0;
    double best_angle = 1e300;
    for (std::size_t k = 0; k < m; ++k) {
      if (m == 2 && k == 1) break;  // two clusters are one pair, not two
      const double a = angleBetween(out[k].mean, out[(k + 1) % m].mean);
      if (a < best_angle) best_angle = a, best = k;
    }
    if (!(best_angle < threshold)) break;
    VirtualObstacle& a = out[best];
    const std::size_t bi = (best + 1) % m;
    const VirtualObstacle& b = out[bi];
    VirtualObstacle merged;
    merged.count = a.count + b.count;
    merged.mean = averaging == ClusterAveraging::Plain ? Vec2((a.mean + b.mean) / 2)
                                                       : Vec2((a.mean * a.count + b.mean * b.count) / merged.count);
    merged.nearest = a.nearest.squaredNorm() <= b.nearest.squaredNorm() ? a.nearest : b.nearest;
    a = merged;
    out.erase(out.begin() + static_cast<std::ptrdiff_t>(bi));
  }
  for (auto& v : out) v.distance = distance == ClusterDistance::Nearest ? v.nearest.norm() : v.mean.norm();
}

}  // namespace swarmnav
