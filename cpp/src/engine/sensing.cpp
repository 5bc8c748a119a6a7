// Sense: each robot's perception record, from the snapshot of the step's start. Neighbours come
// from the neighbour grid (within vision, thinned by line of sight, in canonical order); obstacle
// readings from the ring of range rays cast against the obstacle index. perception() assembles
// the record the controller receives.
#include <algorithm>
#include <cmath>

#include "engine/world_impl.hpp"

namespace swarmnav {

void World::Impl::senseRobot(int i, Scratch& s) {
  const RobotDef& r = robots[i];
  const Vec2 qi = q(i), pi = p(i);
  const double vision = r.vision_radius;
  ObstacleWorld::Around& near = s.around;
  obstacle_world.around(qi, vision, near);  // every piece a ray or a line of sight could hit

  // Every candidate of the 3×3 cells is written, and kept only if within vision: no branch to
  // mispredict per candidate. Then the line of sight thins the kept ones (visit order throughout).
  auto& tmp = s.candidates;
  auto& where = s.candidate_positions;
  std::size_t kept = 0;
  const double vision2 = vision * vision;
  grid.forEachNearSlot(qi, [&](const NeighbourGrid::Slot& o) {
    if (kept == tmp.size()) tmp.resize(2 * tmp.size() + 16), where.resize(tmp.size());
    const Vec2 qj(o.x, o.y);
    where[kept] = qj;
    const Vec2 d = qj - qi;
    const double dist2 = d.squaredNorm();
    NeighbourReading& c = tmp[kept];
    c.offset = d;
    c.relative_velocity = Vec2(o.vx, o.vy) - pi;
    c.distance = dist2;  // the square for now
    kept += (o.index != i) & (dist2 <= vision2) & (dist2 != 0.0);
  });
  auto& nb = neighbours[i];
  nb.clear();
  const bool los = def.line_of_sight && !near.empty();
  for (std::size_t k = 0; k < kept; ++k) {
    NeighbourReading c = tmp[k];
    c.distance = std::sqrt(c.distance);
    if (los && obstacle_world.blocked(near, where[k], c.distance)) continue;
    nb.push_back(c);
  }
  // Canonical order, so that the sums in the controller never depend on robot indices.
  std::sort(nb.begin(), nb.end(), [](const NeighbourReading& a, const NeighbourReading& b) {
    return a.offset.x() != b.offset.x() ? a.offset.x() < b.offset.x() : a.offset.y() < b.offset.y();
  });

  auto& rd = readings[i];
  rd.clear();
  if (near.empty()) return;  // nothing within range: every ray would miss
  const auto& dirs = *ray_table_of[i];
  obstacle_world.castRing(near, dirs.data(), r.rays, [&](int k, double f) {
    rd.push_back({dirs[k] * (f * vision), f * vision, k});
  });
}

Perception World::Impl::perception(int i, const double* P, const double* V) const {
  const RobotDef& r = robots[i];
  Perception pc;
  pc.position = Vec2(P[2 * i], P[2 * i + 1]);
  pc.velocity = Vec2(V[2 * i], V[2 * i + 1]);
  pc.target = r.target;
  pc.goal_radius = r.goal_radius;
  pc.radius = r.radius;
  pc.max_speed = r.max_speed;
  pc.vision_radius = r.vision_radius;
  pc.rays = r.rays;
  pc.dt = def.dt;
  pc.neighbours = {neighbours[i].data(), neighbours[i].size()};
  pc.obstacles = {readings[i].data(), readings[i].size()};
  return pc;
}

std::vector<std::pair<int, int>> World::sightPairs(const double* positions) const {
  const Impl& m = *impl_;
  NeighbourGrid grid;
  double cell = 0.02;
  for (const auto& r : m.robots) cell = std::max(cell, r.vision_radius);
  grid.build(positions, m.n(), cell);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> near;
  for (int i = 0; i < m.n(); ++i) {
    const Vec2 qi(positions[2 * i], positions[2 * i + 1]);
    bool gathered = false;
    grid.forEachNear(qi, [&](int j) {
      if (j <= i) return;
      const Vec2 qj(positions[2 * j], positions[2 * j + 1]);
      const double d = (qj - qi).norm();
      if (d > std::max(m.robots[i].vision_radius, m.robots[j].vision_radius)) return;
      if (m.def.line_of_sight) {
        if (!gathered) m.obstacle_world.gather(qi, cell, near), gathered = true;
        if (!near.empty() && m.obstacle_world.rayCast(near, qi, qj) <= 1.0) return;
      }
      pairs.emplace_back(i, j);
    });
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

double World::meanNeighbours() const {
  std::size_t s = 0;
  for (const auto& v : impl_->neighbours) s += v.size();
  return impl_->n() ? double(s) / impl_->n() : 0.0;
}

double World::meanRayHits() const {
  std::size_t s = 0;
  for (const auto& v : impl_->readings) s += v.size();
  return impl_->n() ? double(s) / impl_->n() : 0.0;
}

}  // namespace swarmnav
