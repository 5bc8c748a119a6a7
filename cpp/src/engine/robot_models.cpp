// The robot models' share of the world's lifecycle: their values checked when a robot is added,
// and their start state (identities, headings, the latency history) when the world starts. The
// models act in sensing.cpp (the sensor-model seam) and in the commit (world.cpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/errors.hpp"
#include "engine/world_impl.hpp"

namespace swarmnav {

void checkRobotModels(const RobotDef& r, const WorldDef& def, int index) {
  const std::string who = "robot " + std::to_string(index);
  auto bad = [&](const std::string& field, const std::string& why) {
    throw EngineError("robot", index, field, why, who + ": " + why);
  };
  auto sigma = [&](const char* key, double v) {
    if (!(std::isfinite(v) && v >= 0 && v <= 1e6)) bad(key, std::string(key) + " must be 0 to 1e6 (got " + std::to_string(v) + ")");
  };
  auto probability = [&](const char* key, double v) {
    if (!(v >= 0 && v <= 1)) bad(key, std::string(key) + " must be a probability in [0, 1] (got " + std::to_string(v) + ")");
  };
  const SensingDef& m = r.sensing;
  sigma("sensing.ray_noise", m.ray_noise);
  sigma("sensing.ray_noise_relative", m.ray_noise_relative);
  probability("sensing.ray_dropout", m.ray_dropout);
  probability("sensing.ray_spurious", m.ray_spurious);
  sigma("sensing.neighbour_position_noise", m.neighbour_position_noise);
  sigma("sensing.neighbour_velocity_noise", m.neighbour_velocity_noise);
  probability("sensing.neighbour_miss", m.neighbour_miss);
  if (m.latency_steps < 0 || m.latency_steps > kMaxLatencySteps)
    bad("sensing.latency_steps", "sensing.latency_steps must be 0 to " + std::to_string(kMaxLatencySteps) + " (got " +
        std::to_string(m.latency_steps) + ")");
  if (!(m.field_of_view > 0 && m.field_of_view <= 360))
    bad("sensing.field_of_view", "sensing.field_of_view must be > 0 and <= 360 degrees (got " + std::to_string(m.field_of_view) + ")");
  sigma("sensing.self_position_noise", m.self_position_noise);
  sigma("sensing.self_velocity_noise", m.self_velocity_noise);
  sigma("sensing.odometry_drift", m.odometry_drift);
  if (m.rays_hit_robots && !def.robot_bodies)
    bad("sensing.rays_hit_robots", "sensing.rays_hit_robots needs the robots' Box2D bodies (WorldDef::robot_bodies)");
  sigma("actuation.velocity_noise", r.actuation.velocity_noise);
  sigma("actuation.max_acceleration", r.actuation.max_acceleration);
  sigma("actuation.lag", r.actuation.lag);
  const KinematicsDef& k = r.kinematics;
  if (k.kind != Kinematics::Holonomic && k.kind != Kinematics::Unicycle) bad("kinematics", "kinematics must be holonomic or unicycle");
  if (!(std::isfinite(k.max_angular_speed) && k.max_angular_speed > 0 && k.max_angular_speed <= 1e6))
    bad("max_angular_speed", "max_angular_speed must be > 0 and <= 1e6 rad/s (got " + std::to_string(k.max_angular_speed) + ")");
  sigma("wheel_base", k.wheel_base);
  sigma("lookahead", k.lookahead);
}

double sensingMargin(const RobotDef& r, double dt) {
  // Three σ of what the robot reads wrongly where it matters, a body length away; a neighbour seen
  // latency_steps late may have come that many steps of max_speed nearer; a velocity believed or
  // commanded wrongly drifts for the ten steps or so of a braking manoeuvre.
  const SensingDef& m = r.sensing;
  const double near = 2 * r.radius;
  const double ray = 3 * std::hypot(m.ray_noise, m.ray_noise_relative * near);
  const double neighbour = 3 * std::sqrt(2.0) * m.neighbour_position_noise + m.latency_steps * dt * r.max_speed;
  const double velocity = 3 * std::hypot(m.self_velocity_noise, r.actuation.velocity_noise) * 10 * dt;
  return std::max(ray, neighbour) + velocity;
}

void World::Impl::startModels() {
  const int N = n();
  identity.resize(N);
  models_on.assign(N, 0);
  belief.resize(N);
  sensing_margin.assign(N, 0.0);
  neighbour_index.resize(N);
  motion.resize(N);
  int depth = 0;
  for (int i = 0; i < N; ++i) {
    const RobotDef& r = robots[i];
    identity[i] = r.identity >= 0 ? static_cast<std::uint64_t>(r.identity) : static_cast<std::uint64_t>(i);
    models_on[i] = r.sensing.any();
    depth = std::max(depth, r.sensing.latency_steps);
    const bool unicycle = r.kinematics.kind == Kinematics::Unicycle;
    track_headings = track_headings || unicycle || r.sensing.field_of_view < 360.0;
    record_headings = record_headings || unicycle;
    // Start heading: along the start velocity, else towards the target.
    const Vec2 v = p(i), to = r.target - q(i);
    double& h = motion[i].heading;
    h = v.squaredNorm() > 0 ? std::atan2(v.y(), v.x()) : (to.squaredNorm() > 0 ? std::atan2(to.y(), to.x()) : 0.0);
    if (unicycle) {  // a unicycle starts moving along its heading only
      const Vec2 dir(std::cos(h), std::sin(h));
      const Vec2 along = dir * v.dot(dir);
      vel[2 * i] = along.x(), vel[2 * i + 1] = along.y();
    }
    belief[i] = {q(i), p(i)};
    sensing_margin[i] = sensingMargin(r, def.dt);
  }
  motion_back = motion;
  motion_moves = track_headings;
  for (const auto& r : robots) motion_moves = motion_moves || r.sensing.odometry_drift > 0;
  if (depth > 0) history.reset(N, depth, pos.data(), vel.data());
}

std::vector<double> World::headings() const {
  std::vector<double> out;
  out.reserve(impl_->motion.size());
  for (const auto& m : impl_->motion) out.push_back(m.heading);
  return out;
}

}  // namespace swarmnav
