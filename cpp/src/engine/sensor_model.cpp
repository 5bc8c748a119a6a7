#include "engine/sensor_model.hpp"

#include <algorithm>
#include <cmath>

namespace swarmnav {

void readRays(const SensingDef& m, const RobotDraws& draws, const Vec2* dirs, int rays, double vision,
              std::vector<ObstacleReading>& readings, std::vector<ObstacleReading>& scratch) {
  const bool noisy = m.ray_noise > 0 || m.ray_noise_relative > 0;
  if (noisy || m.ray_dropout > 0) {
    std::size_t kept = 0;
    for (const ObstacleReading& truth : readings) {
      double d = truth.distance;
      if (noisy) {
        const double sigma = std::sqrt(m.ray_noise * m.ray_noise +
                                       (m.ray_noise_relative * d) * (m.ray_noise_relative * d));
        d += sigma * draws.normals(Stream::RayRange, static_cast<std::uint64_t>(truth.ray)).z0;
        if (d > vision) continue;  // past the range: the ray reads no hit
        d = std::max(d, kMinRayRange);
      }
      if (m.ray_dropout > 0 && draws.uniforms(Stream::RayDropout, static_cast<std::uint64_t>(truth.ray))[0] < m.ray_dropout)
        continue;
      readings[kept++] = {dirs[truth.ray] * d, d, truth.ray};
    }
    readings.resize(kept);
  }
  if (m.ray_spurious <= 0) return;
  // Every ray may read a spurious short hit, so walk the whole ring, merging the hits in ray order.
  scratch.clear();
  std::size_t next = 0;
  for (int k = 0; k < rays; ++k) {
    const bool hit = next < readings.size() && readings[next].ray == k;
    const double d = hit ? readings[next].distance : vision;
    const auto u = draws.uniforms(Stream::RaySpurious, static_cast<std::uint64_t>(k));
    if (u[0] < m.ray_spurious) {
      const double s = std::max(u[1] * d, kMinRayRange);
      scratch.push_back({dirs[k] * s, s, k});
    } else if (hit) {
      scratch.push_back(readings[next]);
    }
    next += hit;
  }
  readings.swap(scratch);
}

bool inFieldOfView(const Vec2& offset, double heading, double fov) {
  if (fov >= 360.0) return true;
  const Vec2 ahead(std::cos(heading), std::sin(heading));
  const double bearing = std::atan2(cross(ahead, offset), ahead.dot(offset));  // (−π, π], 0 = straight ahead
  return std::abs(bearing) <= fov * (M_PI / 360.0);
}

void perceiveNeighbours(const SensingDef& m, const RobotDraws& draws, double heading,
                        std::vector<NeighbourReading>& nb, std::vector<std::uint64_t>& ids) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < nb.size(); ++k) {
    NeighbourReading r = nb[k];
    const std::uint64_t id = ids[k];
    if (!inFieldOfView(r.offset, heading, m.field_of_view)) continue;
    if (m.neighbour_miss > 0 && draws.uniforms(Stream::NeighbourMiss, id)[0] < m.neighbour_miss) continue;
    if (m.neighbour_position_noise > 0) {
      const auto z = draws.normals(Stream::NeighbourPosition, id);
      r.offset += m.neighbour_position_noise * Vec2(z.z0, z.z1);
      // A reading on top of the robot itself carries no direction: keep it a hair away, as seen.
      const double d = r.offset.norm();
      r.distance = d > 1e-9 ? d : 1e-9;
      if (!(d > 1e-9)) r.offset = nb[k].offset * (1e-9 / std::max(nb[k].distance, 1e-300));
    }
    if (m.neighbour_velocity_noise > 0) {
      const auto z = draws.normals(Stream::NeighbourVelocity, id);
      r.relative_velocity += m.neighbour_velocity_noise * Vec2(z.z0, z.z1);
    }
    nb[kept] = r;
    ids[kept] = id;
    ++kept;
  }
  nb.resize(kept);
  ids.resize(kept);
  // Canonical order (the engine's: by offset), so that the controller's sums never depend on robot order.
  std::vector<std::size_t> order(kept);
  for (std::size_t k = 0; k < kept; ++k) order[k] = k;
  auto before = [&](std::size_t a, std::size_t b) {
    const Vec2& x = nb[a].offset;
    const Vec2& y = nb[b].offset;
    return x.x() != y.x() ? x.x() < y.x() : (x.y() != y.y() ? x.y() < y.y() : ids[a] < ids[b]);
  };
  if (!std::is_sorted(order.begin(), order.end(), before)) {
    std::sort(order.begin(), order.end(), before);
    std::vector<NeighbourReading> nb2(kept);
    std::vector<std::uint64_t> ids2(kept);
    for (std::size_t k = 0; k < kept; ++k) nb2[k] = nb[order[k]], ids2[k] = ids[order[k]];
    nb.swap(nb2);
    ids.swap(ids2);
  }
}

OwnBelief believeSelf(const SensingDef& m, const RobotDraws& draws, const Vec2& position, const Vec2& velocity,
                      const Vec2& drift) {
  OwnBelief b{position + drift, velocity};
  if (m.self_position_noise > 0) {
    const auto z = draws.normals(Stream::SelfPosition, 0);
    b.position += m.self_position_noise * Vec2(z.z0, z.z1);
  }
  if (m.self_velocity_noise > 0) {
    const auto z = draws.normals(Stream::SelfVelocity, 0);
    b.velocity += m.self_velocity_noise * Vec2(z.z0, z.z1);
  }
  return b;
}

Vec2 driftAfterStep(const SensingDef& m, const RobotDraws& draws, const Vec2& drift, double dt) {
  if (m.odometry_drift <= 0) return drift;
  const auto z = draws.normals(Stream::OdometryDrift, 0);
  return drift + m.odometry_drift * std::sqrt(dt) * Vec2(z.z0, z.z1);
}

}  // namespace swarmnav
