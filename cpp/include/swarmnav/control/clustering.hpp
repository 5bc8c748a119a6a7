#pragma once
/// @file clustering.hpp
/// The obstacle-clustering agent (paper 2.4, SPEC 4.4): merges distance vectors that are closer
/// in angle than a threshold into virtual obstacles, until no pair is below the threshold.
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// How two merged vectors are averaged.
enum class ClusterAveraging : int {
  Plain = 0,    ///< (a + b)/2: chains along a whole wall once the threshold exceeds ~2 ray spacings
  Weighted = 1  ///< count-weighted mean of the member hits: clusters stay some 30° wide
};
/// Which distance a virtual obstacle keeps for the potential force.
enum class ClusterDistance : int {
  Nearest = 0,  ///< the nearest member hit (a flat wall is not pushed farther away)
  Average = 1   ///< the length of the averaged vector
};

/// The order in which pairs are merged.
enum class ClusterOrder : int {
  Sequential = 0,    ///< round the ring from its widest gap, merging each next vector into the running cluster
  SmallestFirst = 1  ///< always the pair with the smallest angle (stays balanced: a wall ends as several)
};

/// One virtual obstacle.
struct VirtualObstacle {
  Vec2 mean{0.0, 0.0};     ///< the averaged distance vector, m
  Vec2 nearest{0.0, 0.0};  ///< the nearest member hit, m
  double distance = 0.0;   ///< the distance kept (ClusterDistance), m
  int count = 0;           ///< member hits
};

/// Clusters one robot's readings (given in ray order, i.e. by increasing angle), merging pairs
/// of angular neighbours below `threshold` (radians) until no such pair is left. With
/// Sequential order and Plain averaging the running mean lags behind the newest hit, so the
/// hits of a whole wall (or of a C seen from inside) chain into one virtual obstacle.
void clusterObstacles(Span<ObstacleReading> readings, double threshold, ClusterAveraging averaging,
                      ClusterDistance distance, std::vector<VirtualObstacle>& out,
                      ClusterOrder order = ClusterOrder::Sequential);

/// Angle between two vectors in [0, π].
double angleBetween(const Vec2& a, const Vec2& b);

}  // namespace swarmnav
