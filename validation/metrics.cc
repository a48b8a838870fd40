#include "validation/metrics.h"

#include <cmath>

#include "validation/point_grid.h"

namespace vrg {

double MeanOfFinite(const std::vector<double>& v) {
  double s = 0;
  int64_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) s += x, ++n;
  }
  return n > 0 ? s / n : NAN;
}

double NocsDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt,
                    double max_edge_m) {
  double s = 0;
  for (size_t i = 0; i < pred.size(); ++i) s += Norm(ToDouble(pred[i]) - ToDouble(gt[i]));
  return pred.empty() ? NAN : max_edge_m * s / static_cast<double>(pred.size());
}

double CorrespondenceDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt) {
  double s = 0;
  for (size_t i = 0; i < pred.size(); ++i) s += Norm(ToDouble(pred[i]) - ToDouble(gt[i]));
  return pred.empty() ? NAN : s / static_cast<double>(pred.size());
}

double ChamferDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  for (const auto* v : {&a, &b}) {
    for (const Vec3f& p : *v) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return NAN;
    }
  }
  if (a.empty() || b.empty()) return NAN;
  auto one_way = [](const std::vector<Vec3f>& from, const std::vector<Vec3f>& to) {
    const PointGrid grid(to, 0.01);
    double s = 0;
    for (const Vec3f& p : from) s += Norm(ToDouble(p) - ToDouble(to[grid.Nearest(p)]));
    return s / static_cast<double>(from.size());
  };
  return 0.5 * (one_way(a, b) + one_way(b, a));
}

std::array<double, 5> Accuracies(const std::vector<double>& d) {
  std::array<double, 5> a{};
  if (d.empty()) return a;
  for (size_t k = 0; k < 5; ++k) {
    int64_t ok = 0;
    for (double x : d) ok += std::isfinite(x) && x <= kAccuracyThresholdsM[k];  // NaN fails
    a[k] = static_cast<double>(ok) / static_cast<double>(d.size());
  }
  return a;
}

std::vector<int> GripIntervals(const std::vector<bool>& g) {
  std::vector<int> id(g.size(), -1);
  int next = 0;
  size_t t = 0;
  while (t < g.size()) {
    if (!g[t]) {
      ++t;
      continue;
    }
    // Open at the first grasping frame; include frames up to and including the first frame with
    // both hands free (or the video's last frame).
    const int cur = next++;
    while (t < g.size()) {
      id[t] = cur;
      if (!g[t]) {
        ++t;
        break;
      }
      ++t;
    }
  }
  return id;
}

}  // namespace vrg
