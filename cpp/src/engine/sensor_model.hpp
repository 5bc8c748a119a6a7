#pragma once
// The sensor model: what a robot perceives, formed from what is true. Pure functions of the truth,
// the robot's SensingDef and its keyed draws (counter_rng.hpp); the engine's sensing stage calls
// them in one place (the seam) and never inside a controller.
#include <cstdint>
#include <vector>

#include "engine/counter_rng.hpp"
#include "engine/robot_models.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Shortest range a noisy or spurious ray reports, m: keeps every reading a direction.
constexpr double kMinRayRange = 1e-3;

/// The ray ring as the robot reads it. `readings` holds the true hits in ray order and is replaced
/// by the read ones, in ray order: each hit's range gets Gaussian noise of σ = √(ray_noise² +
/// (ray_noise_relative·d)²) (a reading past the vision radius is no hit; below kMinRayRange it
/// reads kMinRayRange), then drops out with probability ray_dropout; then every ray, hit or not,
/// reads a spurious hit with probability ray_spurious, at a range uniform in [0, d) where d is its
/// range so far (the vision radius when it had no hit). `dirs` holds the rays' unit directions.
void readRays(const SensingDef& model, const RobotDraws& draws, const Vec2* dirs, int rays, double vision,
              std::vector<ObstacleReading>& readings, std::vector<ObstacleReading>& scratch);

/// The neighbours as the robot perceives them. `neighbours` holds what it would see (after any
/// latency was applied), `identities` each one's robot identity (draws are keyed by it, so the
/// result does not depend on robot order). Removes those outside the field of view (centred on
/// `heading`, rad), then each with probability neighbour_miss, adds Gaussian noise to the offset
/// and the relative velocity (per axis), recomputes the distances and restores canonical order.
void perceiveNeighbours(const SensingDef& model, const RobotDraws& draws, double heading,
                        std::vector<NeighbourReading>& neighbours, std::vector<std::uint64_t>& identities);

/// Whether an offset lies within the field of view (degrees, centred on `heading`, rad).
bool inFieldOfView(const Vec2& offset, double heading, double field_of_view_degrees);

/// What the robot believes about itself.
struct OwnBelief {
  Vec2 position{0.0, 0.0};
  Vec2 velocity{0.0, 0.0};
};

/// Its belief of its own state: truth plus odometry drift plus white Gaussian noise per axis.
OwnBelief believeSelf(const SensingDef& model, const RobotDraws& draws, const Vec2& position, const Vec2& velocity,
                      const Vec2& drift);

/// The odometry drift after one more step of length dt: a random walk of σ = odometry_drift·√dt per axis.
Vec2 driftAfterStep(const SensingDef& model, const RobotDraws& draws, const Vec2& drift, double dt);

}  // namespace swarmnav
