// Record: the trajectory frames (positions, velocities, float64 or float32) every record_every
// steps, and with introspection the decisions behind each frame (event, the weight and term of each
// entry of the controller's term table, force).
#include "engine/world_impl.hpp"

namespace swarmnav {

void World::Impl::record() {
  if (def.record_every <= 0 || step % def.record_every != 0) return;
  if (def.record_float32) {
    frame_pos32.insert(frame_pos32.end(), pos.begin(), pos.end());
    if (def.record_velocities) frame_vel32.insert(frame_vel32.end(), vel.begin(), vel.end());
  } else {
    frame_pos.insert(frame_pos.end(), pos.begin(), pos.end());
    if (def.record_velocities) frame_vel.insert(frame_vel.end(), vel.begin(), vel.end());
  }
  frame_time.push_back(step * def.dt);
  if (record_headings)
    for (const Motion& m : motion) frame_heading.push_back(m.heading);
  if (step == 0) recordIntrospection();  // frame 0 has no decision behind it
  ++frames;
}

void World::Impl::recordIntrospection() {
  if (!def.introspection || def.record_every <= 0 || step % def.record_every != 0) return;
  const int N = n();
  const bool fresh = step > 0;  // frame 0 has no decision behind it
  const std::size_t T = terms.size();  // the controller's term table
  for (int i = 0; i < N; ++i) {
    const Decision d = fresh ? decisions[i] : Decision{};
    frame_event.push_back(static_cast<std::uint8_t>(d.event));
    for (std::size_t t = 0; t < T; ++t) frame_weights.push_back(static_cast<float>(d.weights[t]));
    for (std::size_t t = 0; t < T; ++t) {
      frame_terms.push_back(static_cast<float>(d.terms[t].x()));
      frame_terms.push_back(static_cast<float>(d.terms[t].y()));
    }
    frame_forces.push_back(static_cast<float>(d.force.x()));
    frame_forces.push_back(static_cast<float>(d.force.y()));
  }
}

std::int64_t World::frameCount() const { return impl_->frames; }
const std::vector<double>& World::framePositions() const { return impl_->frame_pos; }
const std::vector<double>& World::frameHeadings() const { return impl_->frame_heading; }
const std::vector<double>& World::frameVelocities() const { return impl_->frame_vel; }
const std::vector<float>& World::framePositionsF32() const { return impl_->frame_pos32; }
const std::vector<float>& World::frameVelocitiesF32() const { return impl_->frame_vel32; }
const std::vector<double>& World::frameTimes() const { return impl_->frame_time; }
const std::vector<std::uint8_t>& World::frameEvents() const { return impl_->frame_event; }
const std::vector<float>& World::frameWeights() const { return impl_->frame_weights; }
const std::vector<float>& World::frameTerms() const { return impl_->frame_terms; }
const std::vector<float>& World::frameForces() const { return impl_->frame_forces; }

std::uint64_t World::recordingBytes(std::int64_t steps) const {
  const Impl& m = *impl_;
  const std::int64_t k = m.def.record_every;
  if (k <= 0 || steps < 0) return 0;
  // Frames at the multiples of k in (step, step + steps], and frame 0 if the world has not started.
  const std::int64_t from = m.step, to = m.step + steps;
  const std::uint64_t frames = static_cast<std::uint64_t>(to / k - from / k + (m.started ? 0 : 1));
  bool headings = m.record_headings;
  if (!m.started)
    for (const auto& r : m.robots) headings = headings || r.kinematics.kind == Kinematics::Unicycle;
  const FrameBytes b =
      recordingFrameBytes(m.def.record_float32, m.def.record_velocities, headings, m.def.introspection, terms().size());
  return frames * (b.per_robot * static_cast<std::uint64_t>(m.n()) + b.per_frame);
}

FrameBytes recordingFrameBytes(bool float32, bool velocities, bool headings, bool introspection, std::size_t terms) {
  const std::uint64_t real = float32 ? 4 : 8;
  FrameBytes b;
  b.per_robot = 2 * real + (velocities ? 2 * real : 0) + (headings ? 8 : 0);
  if (introspection) b.per_robot += 1 + 4 * terms + 8 * terms + 8;  // event, weights, terms, force
  b.per_frame = 8;                                                  // the frame's time
  return b;
}

std::uint64_t World::recordedBytes() const {
  const Impl& m = *impl_;
  return m.frame_pos.size() * 8 + m.frame_vel.size() * 8 + m.frame_pos32.size() * 4 + m.frame_vel32.size() * 4 +
         m.frame_time.size() * 8 + m.frame_heading.size() * 8 + m.frame_event.size() + 4 * (m.frame_weights.size() + m.frame_terms.size() +
                                                              m.frame_forces.size());
}

}  // namespace swarmnav
