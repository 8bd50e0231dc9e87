// SPDX-License-Identifier: MIT
// Small deterministic PRNG (splitmix64 seeding + xoshiro256**) and the few distributions synth needs.
#pragma once

#include <cstdint>

namespace cuboid::synth {

/// splitmix64 step (Steele, Lea, Flood 2014): advances `state` and returns a well-mixed
/// 64-bit value. Used to seed Rng and to hash (seed, frame, stream) into sub-seeds.
inline std::uint64_t splitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Stateless 64-bit mix of a key (one splitmix64 round): the same key always gives the same
/// value, on every platform. Used for lattice textures and per-pixel noise.
inline std::uint64_t hash64(std::uint64_t key) {
  std::uint64_t s = key;
  return splitMix64(s);
}

/// xoshiro256** 1.0 (Blackman & Vigna, public domain reference algorithm). Integer-only, so
/// the stream is bit-identical on x86-64 and aarch64. Not cryptographic.
class Rng {
public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (std::uint64_t& word : s_) word = splitMix64(sm);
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

  /// Uniform in [0, 1) with 53 random bits (exact conversion, no rounding differences).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (hi >= lo). Multiply-shift reduction; bias < 2^-32.
  int uniformInt(int lo, int hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
    return lo + static_cast<int>(((next() >> 32) * span) >> 32);
  }
  /// True with probability p.
  bool chance(double p) { return uniform() < p; }
  /// Zero-mean, unit-variance, approximately normal: the sum of four uniforms (Irwin-Hall,
  /// variance 4/12) scaled by sqrt(3). Bounded to +-3.46; avoids log/cos (libm) so the
  /// values are the same on every platform.
  double normal() {
    const double sum = uniform() + uniform() + uniform() + uniform();
    return (sum - 2.0) * 1.7320508075688772;
  }

private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace cuboid::synth
