#pragma once
// Reproducible random numbers. Every stream is derived from (run seed, purpose, index) by
// a hash, so a sensor frame, a run or a test draws the same numbers on its own, whatever
// ran before it and however many threads there are.
#include <cmath>
#include <cstdint>

namespace mmx {

/// SplitMix64 finaliser: a good 64-bit mixing function.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Seed for a stream identified by (seed, purpose, index).
inline std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t purpose, std::uint64_t index) {
  return mix64(mix64(mix64(seed) ^ purpose) ^ index);
}

/// Small, fast, portable generator (xoshiro256**) with a portable normal deviate, so the
/// numbers do not depend on the standard library's distribution implementations.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : s_) {
      seed = mix64(seed);
      s = seed;
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return (next() >> 11) * 0x1.0p-53; }
  /// Standard normal deviate (Box–Muller, one value per call, no cached state).
  double normal() {
    double u[2];
    normalUniforms(u);
    return boxMuller(u[0], u[1]);
  }
  /// The two uniforms normal() draws, u[0] in (0, 1], u[1] in [0, 1): drawn in order, their
  /// boxMuller() may run anywhere (in parallel) and gives normal()'s value.
  void normalUniforms(double u[2]) {
    u[0] = 1.0 - uniform();
    u[1] = uniform();
  }
  static double boxMuller(double u1, double u2) {
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace mmx
