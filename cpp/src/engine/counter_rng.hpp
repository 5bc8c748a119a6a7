#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, robot, step, stream, index),
// so a run's noise never depends on the thread count, the order robots are visited in, or which
// draws came before. The generator is Philox4x64-10 (Salmon et al., "Parallel random numbers: as
// easy as 1, 2, 3", SC'11), the one numpy ships as numpy.random.Philox; the tests compare with it.
#include <array>
#include <cmath>
#include <cstdint>

namespace swarmnav {

/// Philox4x64-10 of a 4-word counter under a 2-word key: 4 independent uniform 64-bit words.
inline std::array<std::uint64_t, 4> philox4x64(std::array<std::uint64_t, 4> ctr, std::array<std::uint64_t, 2> key) {
  constexpr std::uint64_t M0 = 0xD2E7470EE14C6C93ULL, M1 = 0xCA5A826395121157ULL;
  constexpr std::uint64_t W0 = 0x9E3779B97F4A7C15ULL, W1 = 0xBB67AE8584CAA73BULL;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) key[0] += W0, key[1] += W1;
    const unsigned __int128 p0 = static_cast<unsigned __int128>(M0) * ctr[0];
    const unsigned __int128 p1 = static_cast<unsigned __int128>(M1) * ctr[2];
    const std::uint64_t hi0 = static_cast<std::uint64_t>(p0 >> 64), lo0 = static_cast<std::uint64_t>(p0);
    const std::uint64_t hi1 = static_cast<std::uint64_t>(p1 >> 64), lo1 = static_cast<std::uint64_t>(p1);
    ctr = {hi1 ^ ctr[1] ^ key[0], lo1, hi0 ^ ctr[3] ^ key[1], lo0};
  }
  return ctr;
}

/// What a draw is for: each noise kind has a stream of its own, so switching one kind on
/// never changes the numbers another kind gets.
enum class Stream : std::uint64_t {
  RayRange = 1,
  RayDropout = 2,
  RaySpurious = 3,
  NeighbourPosition = 4,
  NeighbourVelocity = 5,
  NeighbourMiss = 6,
  SelfPosition = 7,
  SelfVelocity = 8,
  OdometryDrift = 9,
  ActuationVelocity = 10,
};

/// Uniform double in [0, 1) from the top 53 bits of a word.
inline double unitOpen1(std::uint64_t w) { return static_cast<double>(w >> 11) * 0x1.0p-53; }
/// Uniform double in (0, 1] (safe under log).
inline double unitOpen0(std::uint64_t w) { return static_cast<double>((w >> 11) + 1) * 0x1.0p-53; }

/// The draws of one robot in one step: a keyed family of counters.
class RobotDraws {
 public:
  /// @param seed the run's seed; @param robot the robot's identity (not its index: the same robot
  /// gets the same numbers whatever order robots were created in); @param step the step number.
  RobotDraws(std::uint64_t seed, std::uint64_t robot, std::uint64_t step) : seed_(seed), robot_(robot), step_(step) {}

  /// Four uniform words for (stream, index): index numbers the rays, neighbours, axes... of a stream.
  std::array<std::uint64_t, 4> words(Stream stream, std::uint64_t index) const {
    return philox4x64({index, static_cast<std::uint64_t>(stream), robot_, step_}, {seed_, kKeyHigh});
  }
  /// Four uniforms in [0, 1).
  std::array<double, 4> uniforms(Stream stream, std::uint64_t index) const {
    const auto w = words(stream, index);
    return {unitOpen1(w[0]), unitOpen1(w[1]), unitOpen1(w[2]), unitOpen1(w[3])};
  }
  /// Two independent standard normals (Box–Muller on words 0 and 1); words 2 and 3 as uniforms.
  struct Normals {
    double z0, z1, u2, u3;
  };
  Normals normals(Stream stream, std::uint64_t index) const {
    const auto w = words(stream, index);
    const double r = std::sqrt(-2.0 * std::log(unitOpen0(w[0])));
    const double a = 2.0 * M_PI * unitOpen1(w[1]);
    return {r * std::cos(a), r * std::sin(a), unitOpen1(w[2]), unitOpen1(w[3])};
  }

 private:
  static constexpr std::uint64_t kKeyHigh = 0x736E61766E6F6973ULL;  // fixed second key word
  std::uint64_t seed_, robot_, step_;
};

}  // namespace swarmnav
