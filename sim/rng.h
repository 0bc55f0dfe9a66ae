#pragma once
// Seeded random numbers, owned by the caller (never global). Own implementations so that the
// same seed gives the same bits with any standard library: PCG32 (O'Neill, pcg-random.org,
// XSH-RR output), seeded through SplitMix64.

#include <cstdint>

namespace sim {

/// SplitMix64 step (Steele, Lea, Flood 2014): a good mixer for deriving seeds.
inline std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Derives an independent seed from a base seed and a stream index (e.g. an environment).
inline std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t stream) {
  std::uint64_t s = base ^ (stream * 0xD1B54A32D192ED03ull);
  SplitMix64(s);
  return SplitMix64(s);
}

class Pcg32 {
 public:
  Pcg32() : Pcg32(0) {}
  explicit Pcg32(std::uint64_t seed) {
    std::uint64_t s = seed;
    inc_ = (SplitMix64(s) << 1u) | 1u;
    state_ = 0;
    Next();
    state_ += SplitMix64(s);
    Next();
  }

  std::uint32_t Next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
  }

  std::uint64_t Next64() {
    const std::uint64_t hi = Next();
    return (hi << 32) | Next();
  }

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next64() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Uniform integer in [0, n), n >= 1, without modulo bias (Lemire's method).
  std::uint32_t Below(std::uint32_t n) {
    std::uint64_t m = static_cast<std::uint64_t>(Next()) * n;
    auto low = static_cast<std::uint32_t>(m);
    if (low < n) {
      const std::uint32_t threshold = (0u - n) % n;
      while (low < threshold) {
        m = static_cast<std::uint64_t>(Next()) * n;
        low = static_cast<std::uint32_t>(m);
      }
    }
    return static_cast<std::uint32_t>(m >> 32);
  }

  bool operator==(const Pcg32&) const = default;

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_ = 1;
};

}  // namespace sim
