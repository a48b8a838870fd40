// Exact nearest neighbours of 3-D points on a uniform grid, shared by the trackers and the
// metrics. Shells of cells grow around the query until no closer point can exist; far from every
// point a linear scan takes over. Ties break by index, so results are deterministic. The cells
// are a dense array over the points' bounding box (points sorted by cell, CSR), so a cell lookup is
// an index computation, not a hash probe.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.h"

namespace vrg {

// Nearest neighbours on a uniform grid (exact: rings grow until no closer point can exist).
class PointGrid {
 public:
  // `cell` (m) is enlarged when the bounding box would need more than 2^22 cells.
  PointGrid(const std::vector<Vec3f>& pts, double cell) : pts_(pts), cell_(cell) {
    if (pts.empty()) return;
    Vec3f lo = pts[0], hi = pts[0];
    for (const Vec3f& p : pts) {
      lo = Vec3f(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
      hi = Vec3f(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    for (;;) {
      origin_ = {CellIndex(lo.x / cell_), CellIndex(lo.y / cell_), CellIndex(lo.z / cell_)};
      const std::array<int64_t, 3> top = Cell(hi);
      for (int a = 0; a < 3; ++a) dims_[a] = top[a] - origin_[a] + 1;
      if (static_cast<double>(dims_[0]) * dims_[1] * dims_[2] <= (1 << 22)) break;
      cell_ *= 2;
    }
    start_.assign(static_cast<size_t>(dims_[0] * dims_[1] * dims_[2]) + 1, 0);
    std::vector<int64_t> of(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      of[i] = Index(Cell(pts[i]));
      ++start_[of[i] + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<int32_t> fill(start_.begin(), start_.end() - 1);
    order_.resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) order_[fill[of[i]]++] = static_cast<int32_t>(i);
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
            const int64_t cell = Index({c[0] + dx, c[1] + dy, c[2] + dz});
            if (cell < 0) continue;
            for (int32_t j = start_[cell]; j < start_[cell + 1]; ++j)
              insert({Dist2(q, pts_[order_[j]]), order_[j]});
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
    return {CellIndex(p.x / cell_), CellIndex(p.y / cell_), CellIndex(p.z / cell_)};
  }
  // The dense index of a cell, or -1 outside the bounding box.
  int64_t Index(const std::array<int64_t, 3>& c) const {
    int64_t at = 0;
    for (int a = 0; a < 3; ++a) {
      const int64_t k = c[a] - origin_[a];
      if (k < 0 || k >= dims_[a]) return -1;
      at = at * dims_[a] + k;
    }
    return at;
  }
  const std::vector<Vec3f>& pts_;
  double cell_;
  std::array<int64_t, 3> origin_{}, dims_{};
  std::vector<int32_t> start_;  // per cell, its first entry in order_ (CSR), plus the end
  std::vector<int32_t> order_;  // point indices sorted by cell
};

}  // namespace vrg
