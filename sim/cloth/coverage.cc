#include "sim/cloth/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vrg {

double ProjectedAreaXZ(const std::vector<Vec3d>& x,
                       const std::vector<std::array<int32_t, 3>>& faces, double cell) {
  double x0 = INFINITY, z0 = INFINITY, x1 = -INFINITY, z1 = -INFINITY;
  for (const Vec3d& p : x) {
    if (!std::isfinite(p.x + p.z)) continue;
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    z0 = std::min(z0, p.z);
    z1 = std::max(z1, p.z);
  }
  if (!(x1 > x0) || !(z1 > z0)) return 0;
  const int nx = static_cast<int>(std::ceil((x1 - x0) / cell)) + 1;
  const int nz = static_cast<int>(std::ceil((z1 - z0) / cell)) + 1;
  std::vector<uint8_t> covered(static_cast<size_t>(nx) * nz, 0);
  for (const auto& f : faces) {
    const Vec2d a(x[f[0]].x, x[f[0]].z), b(x[f[1]].x, x[f[1]].z), c(x[f[2]].x, x[f[2]].z);
    const double area2 = Cross(b - a, c - a);
    if (!std::isfinite(area2) || std::abs(area2) < 1e-14) continue;
    const int i0 =
        std::max(0, static_cast<int>(std::floor((std::min({a.x, b.x, c.x}) - x0) / cell)));
    const int i1 =
        std::min(nx - 1, static_cast<int>(std::ceil((std::max({a.x, b.x, c.x}) - x0) / cell)));
    const int k0 =
        std::max(0, static_cast<int>(std::floor((std::min({a.y, b.y, c.y}) - z0) / cell)));
    const int k1 =
        std::min(nz - 1, static_cast<int>(std::ceil((std::max({a.y, b.y, c.y}) - z0) / cell)));
    for (int k = k0; k <= k1; ++k) {
      for (int i = i0; i <= i1; ++i) {
        const Vec2d p(x0 + (i + 0.5) * cell, z0 + (k + 0.5) * cell);
        // Inside if the three edge functions agree in sign with the triangle's orientation.
        const double w0 = Cross(b - a, p - a), w1 = Cross(c - b, p - b), w2 = Cross(a - c, p - c);
        const bool inside =
            area2 > 0 ? (w0 >= 0 && w1 >= 0 && w2 >= 0) : (w0 <= 0 && w1 <= 0 && w2 <= 0);
        if (inside) covered[static_cast<size_t>(k) * nx + i] = 1;
      }
    }
  }
  size_t count = 0;
  for (uint8_t v : covered) count += v;
  return static_cast<double>(count) * cell * cell;
}

std::vector<Vec3d> FlatPositions(const SimModel& m) {
  const Rigid3d lay = FlatOnTable(m, 0);
  std::vector<Vec3d> x(m.rest.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = lay * m.rest[i];
  return x;
}

double FlatArea(const SimModel& m) { return ProjectedAreaXZ(FlatPositions(m), m.garment.faces); }

double Coverage(const SimModel& m, const std::vector<Vec3d>& positions) {
  const double flat = FlatArea(m);
  return flat > 0 ? ProjectedAreaXZ(positions, m.garment.faces) / flat : 0;
}

}  // namespace vrg
