#include "swarmnav/control/clustering.hpp"

#include <cmath>

namespace swarmnav {

double angleBetween(const Vec2& a, const Vec2& b) { return std::atan2(std::abs(cross(a, b)), a.dot(b)); }

namespace {

VirtualObstacle merge(const VirtualObstacle& a, const VirtualObstacle& b, ClusterAveraging averaging) {
  VirtualObstacle m;
  m.count = a.count + b.count;
  // Average directions and lengths apart: a far hit must not pull the direction towards itself.
  const double la = a.mean.norm(), lb = b.mean.norm();
  const double wa = averaging == ClusterAveraging::Plain ? 0.5 : double(a.count) / m.count;
  const Vec2 dir = wa * a.mean / la + (1 - wa) * b.mean / lb;
  m.mean = dir.normalized() * (wa * la + (1 - wa) * lb);
  m.nearest = a.nearest.squaredNorm() <= b.nearest.squaredNorm() ? a.nearest : b.nearest;
  return m;
}

/// One pass round the ring: each cluster either joins the running one or starts a new one.
bool sequentialPass(std::vector<VirtualObstacle>& ring, double threshold, ClusterAveraging averaging) {
  const std::size_t m = ring.size();
  // Start after the widest gap, so that one wall is not cut in two where the ring begins.
  std::size_t first = 0;
  double widest = -1;
  for (std::size_t k = 0; k < m; ++k) {
    const double a = angleBetween(ring[(k + m - 1) % m].mean, ring[k].mean);
    if (a > widest) widest = a, first = k;
  }
  thread_local std::vector<VirtualObstacle> out;
  out.clear();
  out.push_back(ring[first]);
  for (std::size_t s = 1; s < m; ++s) {
    const VirtualObstacle& next = ring[(first + s) % m];
    if (angleBetween(out.back().mean, next.mean) < threshold)
      out.back() = merge(out.back(), next, averaging);
    else
      out.push_back(next);
  }
  // The ring closes: the last cluster may join the first.
  if (out.size() > 1 && angleBetween(out.back().mean, out.front().mean) < threshold) {
    out.front() = merge(out.back(), out.front(), averaging);
    out.pop_back();
  }
  const bool merged = out.size() < m;
  ring.swap(out);
  return merged;
}

bool smallestPairMerge(std::vector<VirtualObstacle>& ring, double threshold, ClusterAveraging averaging) {
  const std::size_t m = ring.size();
  std::size_t best = 0;
  double best_angle = 1e300;
  for (std::size_t k = 0; k < m; ++k) {
    if (m == 2 && k == 1) break;  // two clusters are one pair, not two
    const double a = angleBetween(ring[k].mean, ring[(k + 1) % m].mean);
    if (a < best_angle) best_angle = a, best = k;
  }
  if (!(best_angle < threshold)) return false;
  const std::size_t bi = (best + 1) % m;
  ring[best] = merge(ring[best], ring[bi], averaging);
  ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(bi));
  return true;
}

}  // namespace

void clusterObstacles(Span<ObstacleReading> readings, double threshold, ClusterAveraging averaging,
                      ClusterDistance distance, std::vector<VirtualObstacle>& out, ClusterOrder order) {
  out.clear();
  for (const ObstacleReading& r : readings) out.push_back({r.offset, r.offset, r.distance, 1});
  // Merge until no pair of angular neighbours is below the threshold (paper 2.4).
  while (out.size() > 1 && (order == ClusterOrder::Sequential ? sequentialPass(out, threshold, averaging)
                                                               : smallestPairMerge(out, threshold, averaging))) {
  }
  for (auto& v : out) v.distance = distance == ClusterDistance::Nearest ? v.nearest.norm() : v.mean.norm();
}

}  // namespace swarmnav
