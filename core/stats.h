// Order statistics for timings and distributions.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace vrg {

// The q-quantile of `v` (q in [0, 1]) by nearest rank; 0 for an empty `v`. Takes a copy: the
// selection reorders it.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace vrg
