#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, stream, index), so a
// simulation gives the same numbers whatever the thread count or the order points are made in.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace slict::sim {

/// The streams of independent draws a simulation uses.
enum class Stream : uint64_t {
  kWorld = 1,
  kTrajectory = 2,
  kImuGyroNoise = 3,
  kImuAccelNoise = 4,
  kImuGyroBias = 5,
  kImuAccelBias = 6,
  kImuInitialBias = 7,
  kLidarRange = 8,
  kLidarDropout = 9,
  kStartPoses = 10,
};

/// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// 64 random bits for draw `index` of `stream` under `seed`.
constexpr uint64_t random_bits(uint64_t seed, Stream stream, uint64_t index) {
  return mix64(mix64(mix64(seed) ^ static_cast<uint64_t>(stream)) ^ index);
}

/// Uniform in (0, 1): 53 random bits, never exactly 0 or 1.
inline double uniform01(uint64_t seed, Stream stream, uint64_t index) {
  const uint64_t bits = random_bits(seed, stream, index) >> 11;
  return (static_cast<double>(bits) + 0.5) * (1.0 / 9007199254740992.0);
}

/// Standard normal by Box-Muller from two uniform draws (indices 2i and 2i+1 of the stream).
inline double gaussian(uint64_t seed, Stream stream, uint64_t index) {
  const double u1 = uniform01(seed, stream, 2 * index);
  const double u2 = uniform01(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// A sequential generator over one stream, for code that draws many numbers in a fixed order
/// (world layout, trajectory wiggles).
class SequenceRng {
 public:
  SequenceRng(uint64_t seed, Stream stream) : seed_(seed), stream_(stream) {}
  double uniform() { return uniform01(seed_, stream_, next_++); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double gaussian() {
    const double u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  uint64_t seed_;
  Stream stream_;
  uint64_t next_ = 0;
};

}  // namespace slict::sim
