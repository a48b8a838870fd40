// A seeded random number generator with a fully specified output sequence (xoshiro256** seeded
// through SplitMix64). The standard library's distributions are implementation-defined, so every
// stage that must be reproducible draws through this class instead: same seed, same numbers, on
// every compiler and machine.
#pragma once

#include <cstdint>

namespace vrg {

class Rng {
 public:
  explicit Rng(uint64_t seed);
  // Derives an independent stream, e.g. Rng(seed).Fork("sleeves").
  Rng Fork(uint64_t stream) const;

  uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (unbiased).
  uint64_t UniformInt(uint64_t n);
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller over two Uniform() draws; pinned like the rest).
  double Normal();

 private:
  Rng() = default;
  uint64_t s_[4] = {0, 0, 0, 0};
};

// SplitMix64 step: a good 64-bit mix, also used to hash ids into seeds.
uint64_t SplitMix64(uint64_t* state);

}  // namespace vrg
