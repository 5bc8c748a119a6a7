// Sense: each robot's perception record, from the snapshot of the step's start. Neighbours come
// from the neighbour grid (within vision, thinned by line of sight, in canonical order); obstacle
// readings from the ring of range rays cast against the obstacle index (and the robots' bodies,
// with sensing.rays_hit_robots). applySensorModel() is the sensor-model seam: the one place where
// the record is made to differ from the truth. perception() assembles what the controller receives.
#include <algorithm>
#include <cmath>

#include "engine/world_impl.hpp"

namespace swarmnav {

void World::Impl::senseRobot(int i, Scratch& s, const ObstacleWorld::Around* near) {
  senseTruth(i, s, near);
  if (models_on[i]) applySensorModel(i, s);
}

void World::Impl::senseTruth(int i, Scratch& s, const ObstacleWorld::Around* given) {
  const RobotDef& r = robots[i];
  const Vec2 qi = q(i), pi = p(i);
  const double vision = r.vision_radius;
  if (!given) obstacle_world.around(qi, vision, s.around);  // every piece a ray or a line of sight could hit
  const ObstacleWorld::Around& near = given ? *given : s.around;

  // Every candidate of the 3×3 cells is written, and kept only if within vision: no branch to
  // mispredict per candidate. Then the line of sight thins the kept ones (visit order throughout).
  // The robot's own slot holds the very coordinates of qi (the grid is built from pos), so its
  // offset is exactly zero: the test dist2 != 0, which drops robots on the very same point, drops it too.
  auto& seen = s.candidate_slots;
  if (seen.size() < grid.nearBound()) seen.resize(grid.nearBound());  // room for every candidate
  std::size_t kept = 0;
  const double vision2 = vision * vision;
  grid.forEachNearSlot(qi, [&](const NeighbourGrid::Slot& o) {
    seen[kept] = &o;
    const double dist2 = (Vec2(o.x, o.y) - qi).squaredNorm();
    kept += (dist2 <= vision2) & (dist2 != 0.0);
  });
  const bool los = def.line_of_sight && !near.empty();
  const bool indexed = models_on[i];  // the sensor model needs to know who each neighbour is
  auto& nb = neighbours[i];
  // Without a sensor model the readings are written straight into the robot's record; with one,
  // into scratch, to be put in canonical order along with their indices.
  auto& tmp = indexed ? s.candidates : nb;
  if (tmp.size() < kept) tmp.resize(kept);
  if (s.candidate_index.size() < kept) s.candidate_index.resize(kept);
  std::size_t visible = 0;
  for (std::size_t k = 0; k < kept; ++k) {
    const NeighbourGrid::Slot& o = *seen[k];
    const Vec2 qj(o.x, o.y);
    NeighbourReading& c = tmp[visible];
    c.offset = qj - qi;
    c.relative_velocity = Vec2(o.vx, o.vy) - pi;
    c.distance = std::sqrt(c.offset.squaredNorm());
    c.radius = o.radius;
    if (los && obstacle_world.blocked(near, qj, c.distance)) continue;
    s.candidate_index[visible++] = o.index;
  }
  auto& index = neighbour_index[i];
  index.clear();
  // Canonical order, so that the sums in the controller never depend on robot indices.
  auto before = [](const NeighbourReading& a, const NeighbourReading& b) {
    return a.offset.x() != b.offset.x() ? a.offset.x() < b.offset.x() : a.offset.y() < b.offset.y();
  };
  if (!indexed) {
    nb.resize(visible);
    std::sort(nb.begin(), nb.end(), before);
  } else {  // the same order, carrying the indices along (ties, robots on one point, by identity)
    auto& order = s.order;
    order.resize(visible);
    for (std::size_t k = 0; k < visible; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      if (before(tmp[a], tmp[b])) return true;
      if (before(tmp[b], tmp[a])) return false;
      return identity[s.candidate_index[a]] < identity[s.candidate_index[b]];
    });
    nb.resize(visible);
    index.resize(visible);
    for (std::size_t k = 0; k < visible; ++k) nb[k] = tmp[order[k]], index[k] = s.candidate_index[order[k]];
  }
  castRays(i, s, near);
}

void World::Impl::castRays(int i, Scratch& s, const ObstacleWorld::Around& near) {
  const RobotDef& r = robots[i];
  const double vision = r.vision_radius;
  auto& rd = readings[i];
  const auto& dirs = *ray_table_of[i];
  if (!r.sensing.rays_hit_robots) {
    if (near.empty()) {  // nothing within range: every ray would miss
      rd.clear();
      return;
    }
    obstacle_world.castRing(near, dirs.data(), r.rays, rd);  // rd = {dirs[k]·(f·vision), f·vision, k} per hit
    return;
  }
  rd.clear();
  // A lidar that sees robots: the closest of the obstacle hit and the hit among the robots'
  // Box2D bodies (float32, as Box2D casts), ray by ray.
  auto& f_obstacle = s.ray_fraction;
  f_obstacle.assign(r.rays, 2.0);
  if (!near.empty()) obstacle_world.castRing(near, dirs.data(), r.rays, f_obstacle.data());
  auto& f_robot = s.robot_fraction;
  f_robot.resize(r.rays);
  bodies.castRing(q(i), dirs.data(), r.rays, vision, i, f_robot.data());
  for (int k = 0; k < r.rays; ++k) {
    const double f = std::min(f_obstacle[k], static_cast<double>(f_robot[k]));
    if (f <= 1.0) rd.push_back({dirs[k] * (f * vision), f * vision, k});
  }
}

void World::Impl::applySensorModel(int i, Scratch& s) {
  // The sensor-model seam: here, and only here, the perception record is made to differ from
  // the truth (robot_models.hpp). Every draw is keyed by (seed, robot identity, step, stream).
  const RobotDef& r = robots[i];
  const SensingDef& m = r.sensing;
  const RobotDraws draws(def.seed, identity[i], static_cast<std::uint64_t>(step));
  const Vec2 qi = q(i), pi = p(i);
  auto& nb = neighbours[i];
  const auto& index = neighbour_index[i];
  if (m.latency_steps > 0) {  // where each neighbour was latency_steps ago, seen from here and now
    for (std::size_t k = 0; k < nb.size(); ++k) {
      const int j = index[k];
      nb[k].offset = history.position(m.latency_steps, j) - qi;
      nb[k].relative_velocity = history.velocity(m.latency_steps, j) - pi;
      nb[k].distance = std::max(nb[k].offset.norm(), 1e-9);
    }
  }
  auto& ids = s.ids;
  ids.resize(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) ids[k] = identity[index[k]];
  perceiveNeighbours(m, draws, motion[i].heading, nb, ids);
  const auto& dirs = *ray_table_of[i];
  readRays(m, draws, dirs.data(), r.rays, r.vision_radius, readings[i], s.rays);
  belief[i] = believeSelf(m, draws, qi, pi, motion[i].drift);
}

Perception World::Impl::perception(int i, const double* P, const double* V) const {
  const RobotDef& r = robots[i];
  Perception pc;
  pc.position = Vec2(P[2 * i], P[2 * i + 1]);
  pc.velocity = Vec2(V[2 * i], V[2 * i + 1]);
  if (models_on[i]) pc.position = belief[i].position, pc.velocity = belief[i].velocity;
  pc.target = r.target;
  pc.goal_radius = r.goal_radius;
  pc.radius = r.radius;
  pc.max_speed = r.max_speed;
  pc.vision_radius = r.vision_radius;
  pc.rays = r.rays;
  pc.dt = def.dt;
  pc.max_acceleration = r.actuation.max_acceleration;
  pc.lag = r.actuation.lag;
  pc.sensing_margin = sensing_margin[i];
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
