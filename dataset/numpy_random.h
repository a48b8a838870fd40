// numpy's legacy RandomState, the parts GarmentTracking's split uses: MT19937 seeded with a 32-bit
// integer (init_genrand, as `RandomState(seed)`), random_interval (masked rejection sampling) and
// the Fisher-Yates `permutation(n)`. Bit-compatible with numpy (tested against /usr/bin/python3).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace vrg {

class Mt19937 {
 public:
  explicit Mt19937(uint32_t seed);
  uint32_t NextU32();
  uint64_t NextU64() { return (static_cast<uint64_t>(NextU32()) << 32) | NextU32(); }

 private:
  std::array<uint32_t, 624> mt_;
  int index_;
};

class NumpyLegacyRandomState {
 public:
  explicit NumpyLegacyRandomState(uint32_t seed) : mt_(seed) {}
  // A uniform integer in [0, max] (numpy's random_interval).
  uint64_t Interval(uint64_t max);
  // numpy.random.RandomState(seed).permutation(n).
  std::vector<int64_t> Permutation(int64_t n);

 private:
  Mt19937 mt_;
};

}  // namespace vrg
