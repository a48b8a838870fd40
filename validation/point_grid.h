// Exact nearest neighbours of 3-D points on a uniform hash grid, shared by the trackers and the
// metrics. Shells of cells grow around the query until no closer point can exist; far from every
// point a linear scan takes over. Ties break by index, so results are deterministic.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/vec.h"

namespace vrg {

// Nearest neighbours on a uniform hash grid (exact: rings grow until no closer point can exist).
class PointGrid {
 public:
  PointGrid(const std::vector<Vec3f>& pts, double cell) : pts_(pts), cell_(cell) {
    for (size_t i = 0; i < pts.size(); ++i)
      cells_[Key(Cell(pts[i]))].push_back(static_cast<int32_t>(i));
  }
  // The k nearest (k <= 8), closest first.
  int KNearest(const Vec3f& q, int k, int32_t* out) const {
    k = std::clamp(k, 1, 8);
    const std::array<int64_t, 3> c = Cell(q);
    std::array<std::pair<double, int32_t>, 8> best;
    int found = 0;
    auto insert = [&](const std::pair<double, int32_t>& cand) {
      if (found == k && !(cand < best[k - 1])) return;
      // Insertion into the sorted list (ties broken by index: deterministic).
      int at = found < k ? found++ : k - 1;
      while (at > 0 && cand < best[at - 1]) {
        best[at] = best[at - 1];
        --at;
      }
      best[at] = cand;
    };
    for (int r = 0; r < 1 << 20; ++r) {
      // Far from every point: a scan is cheaper than growing the shells further.
      const double shell_cells = std::pow(2.0 * r + 1, 3);
      if (r > 1 && shell_cells > 0.1 * static_cast<double>(pts_.size())) {
        found = 0;
        for (size_t i = 0; i < pts_.size(); ++i)
          insert({Dist2(q, pts_[i]), static_cast<int32_t>(i)});
        break;
      }
      for (int64_t dx = -r; dx <= r; ++dx) {
        for (int64_t dy = -r; dy <= r; ++dy) {
          for (int64_t dz = -r; dz <= r; ++dz) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // the shell
            auto it = cells_.find(Key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it == cells_.end()) continue;
            for (int32_t i : it->second) insert({Dist2(q, pts_[i]), i});
          }
        }
      }
      // Points beyond shell r are at least r * cell away.
      if (found >= k && best[k - 1].first <= (r * cell_) * (r * cell_)) break;
      if (found == static_cast<int>(pts_.size()) && found > 0) break;
      if (pts_.empty()) break;
    }
    for (int i = 0; i < found; ++i) out[i] = best[i].second;
    return found;
  }
  int32_t Nearest(const Vec3f& q) const {
    int32_t i = -1;
    KNearest(q, 1, &i);
    return i;
  }

 private:
  static double Dist2(const Vec3f& a, const Vec3f& b) {
    const double x = a.x - b.x, y = a.y - b.y, z = a.z - b.z;
    return x * x + y * y + z * z;
  }
  std::array<int64_t, 3> Cell(const Vec3f& p) const {
    return {static_cast<int64_t>(std::floor(p.x / cell_)),
            static_cast<int64_t>(std::floor(p.y / cell_)),
            static_cast<int64_t>(std::floor(p.z / cell_))};
  }
  static uint64_t Key(const std::array<int64_t, 3>& c) { return CellKey(c[0], c[1], c[2]); }
  const std::vector<Vec3f>& pts_;
  double cell_;
  std::unordered_map<uint64_t, std::vector<int32_t>> cells_;
};

}  // namespace vrg
