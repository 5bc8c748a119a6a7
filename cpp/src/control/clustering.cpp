#include "swarmnav/control/clustering.hpp"

#include <cmath>
#include <limits>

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

/// Smallest pair first, until no pair of angular neighbours is below the threshold: the same
/// merges, in the same order, as measuring every adjacent pair with angleBetween afresh after
/// each merge and merging the first smallest one, with fewer atan2 calls:
/// - A merge changes only the two pairs that touch the merged cluster: only they are measured
///   again; the others keep their angle, shifted with the ring.
/// - A pair whose angle is surely not below the threshold (a·b ≤ 0, or |a × b| above a·b times
///   tan(threshold) widened by 1e-9, far beyond the rounding of both products and of atan2) gets
///   no atan2: it is never merged, and never the smallest pair of a merge that happens, so its
///   value does not matter; it is kept as +∞.
/// - Two clusters are one pair: it merges exactly when its angle is below the threshold, and it
///   needs no atan2 when it is surely below (|a × b| under a·b times tan(threshold) narrowed by
///   1e-9). A ring's last merge is mostly such a pair.
/// (The angles compared do need atan2: the raw hits of neighbouring rays are all one ray spacing
/// apart, so their order, ties included, is the order of the rounded atan2 values.)
void smallestFirstMerges(std::vector<VirtualObstacle>& ring, double threshold, ClusterAveraging averaging) {
  const bool screen = threshold > 0 && threshold < 1.5;
  thread_local double tan_of = 0.0, tan_hi = 0.0, tan_lo = 0.0;  // the threshold is the same call after call
  if (screen && threshold != tan_of)
    tan_of = threshold, tan_hi = std::tan(threshold) * (1 + 1e-9), tan_lo = std::tan(threshold) * (1 - 1e-9);
  constexpr double kSurelyAbove = std::numeric_limits<double>::infinity();
  auto pairAngle = [&](const Vec2& a, const Vec2& b) {
    if (screen) {
      const double d = a.dot(b);
      if (!(d > 0) || std::abs(cross(a, b)) > d * tan_hi) return kSurelyAbove;
    }
    return angleBetween(a, b);
  };
  auto lastPair = [&] {  // two clusters left: merge them if their angle is below the threshold
    const Vec2 &a = ring[0].mean, &b = ring[1].mean;
    bool below = false;
    if (screen) {
      const double d = a.dot(b), c = std::abs(cross(a, b));
      if (!(d > 0) || c > d * tan_hi) return;  // surely not below
      below = c < d * tan_lo;                  // surely below
    }
    if (!below && !(angleBetween(a, b) < threshold)) return;
    ring[0] = merge(ring[0], ring[1], averaging);
    ring.pop_back();
  };
  std::size_t m = ring.size();
  if (m == 2) return lastPair();
  thread_local std::vector<double> angle;  // angle[k]: between ring[k] and ring[(k + 1) % m]
  angle.resize(m);
  for (std::size_t k = 0; k < m; ++k) angle[k] = pairAngle(ring[k].mean, ring[(k + 1) % m].mean);
  while (m > 1) {
    std::size_t best = 0;
    double best_angle = 1e300;
    for (std::size_t k = 0; k < m; ++k)
      if (angle[k] < best_angle) best_angle = angle[k], best = k;
    if (!(best_angle < threshold)) return;
    const std::size_t bi = (best + 1) % m;
    ring[best] = merge(ring[best], ring[bi], averaging);
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(bi));
    angle.erase(angle.begin() + static_cast<std::ptrdiff_t>(bi));
    --m;
    if (m == 2) return lastPair();
    // The merged cluster's index after the erase, and the two pairs it is part of.
    const std::size_t mi = bi == 0 ? m - 1 : best, before = (mi + m - 1) % m;
    angle[before] = pairAngle(ring[before].mean, ring[mi].mean);
    angle[mi] = pairAngle(ring[mi].mean, ring[(mi + 1) % m].mean);
  }
}

}  // namespace

void clusterObstacles(Span<ObstacleReading> readings, double threshold, ClusterAveraging averaging,
                      ClusterDistance distance, std::vector<VirtualObstacle>& out, ClusterOrder order) {
  out.clear();
  for (const ObstacleReading& r : readings) out.push_back({r.offset, r.offset, r.distance, 1});
  // Merge until no pair of angular neighbours is below the threshold (paper 2.4).
  if (order == ClusterOrder::Sequential) {
    while (out.size() > 1 && sequentialPass(out, threshold, averaging)) {
    }
  } else {
    smallestFirstMerges(out, threshold, averaging);
  }
  for (auto& v : out) v.distance = distance == ClusterDistance::Nearest ? v.nearest.norm() : v.mean.norm();
}

}  // namespace swarmnav
