#include "sim/episodes/episode_metrics.h"

#include <algorithm>
#include <cmath>

#include "sim/cloth/coverage.h"

namespace vrg {
namespace {

// The best proper rigid motion of the 2-D points `a` onto `b` (Kabsch in 2-D: the rotation
// angle has a closed form), applied about the centroid of `a`.
struct Motion2 {
  Vec2d from, to;  // centroids of a and b
  double angle = 0;
  Vec2d Apply(const Vec2d& p) const {
    const double c = std::cos(angle), s = std::sin(angle);
    const Vec2d q = p - from;
    return Vec2d(c * q.x - s * q.y, s * q.x + c * q.y) + to;
  }
};

Motion2 FitMotion2(const std::vector<Vec2d>& a, const std::vector<Vec2d>& b) {
  Motion2 m{{0, 0}, {0, 0}, 0};
  const size_t n = a.size();
  if (n == 0) return m;
  for (size_t i = 0; i < n; ++i) {
    m.from = m.from + a[i];
    m.to = m.to + b[i];
  }
  m.from = m.from / static_cast<double>(n);
  m.to = m.to / static_cast<double>(n);
  double sxx = 0, sxy = 0;  // sum of dot and cross of the centred pairs
  for (size_t i = 0; i < n; ++i) {
    const Vec2d p = a[i] - m.from, q = b[i] - m.to;
    sxx += Dot(p, q);
    sxy += Cross(p, q);
  }
  m.angle = std::atan2(sxy, sxx);
  return m;
}

// Mean distance between 2-D point sets after the best proper rigid motion of `a` onto `b`.
double AlignedMeanDistance(const std::vector<Vec2d>& a, const std::vector<Vec2d>& b) {
  const Motion2 m = FitMotion2(a, b);
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += Norm(m.Apply(a[i]) - b[i]);
  return a.empty() ? 0 : sum / static_cast<double>(a.size());
}

}  // namespace

double NormalizedImprovement(double c0, double c1) {
  if (c0 >= 1) return c1 >= c0 ? 1 : -1;
  return std::clamp((c1 - c0) / (1 - c0), -1.0, 1.0);
}

AlignmentResult AlignmentToFlat(const SimModel& m, const std::vector<Vec3d>& positions) {
  const std::vector<Vec3d> flat = FlatPositions(m);
  std::vector<Vec2d> now(flat.size()), goal(flat.size()), mirrored(flat.size());
  for (size_t i = 0; i < flat.size(); ++i) {
    now[i] = {positions[i].x, positions[i].z};
    goal[i] = {flat[i].x, flat[i].z};
    mirrored[i] = {-flat[i].x, flat[i].z};
  }
  AlignmentResult r;
  const double direct = AlignedMeanDistance(now, goal);
  const double mirror = AlignedMeanDistance(now, mirrored);
  r.mirrored = mirror < direct;
  r.mean_distance_m = std::min(direct, mirror);
  const double area = FlatArea(m);
  r.normalized = area > 0 ? r.mean_distance_m / std::sqrt(area) : 0;
  return r;
}

std::vector<Vec3d> FlatGoalInPlace(const SimModel& m, const std::vector<Vec3d>& positions) {
  const std::vector<Vec3d> flat = FlatPositions(m);
  const AlignmentResult a = AlignmentToFlat(m, positions);
  std::vector<Vec2d> now(flat.size()), goal(flat.size());
  for (size_t i = 0; i < flat.size(); ++i) {
    now[i] = {positions[i].x, positions[i].z};
    goal[i] = {a.mirrored ? -flat[i].x : flat[i].x, flat[i].z};
  }
  const Motion2 onto_now = FitMotion2(goal, now);
  std::vector<Vec3d> out(flat.size());
  for (size_t i = 0; i < flat.size(); ++i) {
    const Vec2d g = onto_now.Apply(goal[i]);
    out[i] = {g.x, flat[i].y, g.y};
  }
  return out;
}

double FoldLine::Side(const Vec2d& p) const {
  const Vec2d d = direction / Norm(direction);
  return Dot(p - point, Vec2d(-d.y, d.x));
}

std::vector<Vec3d> ExactFolds(const SimModel& m, const std::vector<FoldLine>& lines) {
  std::vector<Vec3d> x = m.rest;
  for (const FoldLine& line : lines) {
    const Vec2d d = line.direction / Norm(line.direction);
    const Vec2d left(-d.y, d.x);
    for (size_t i = 0; i < x.size(); ++i) {
      if (line.Side(Vec2d(m.rest[i].x, m.rest[i].z)) <= 0) continue;
      const Vec2d p(x[i].x, x[i].z);
      const Vec2d image = p - left * (2 * line.Side(p));
      x[i].x = image.x;
      x[i].z = image.y;
    }
  }
  return x;
}

FoldPairs MakeFoldPairs(const SimModel& m, const FoldLine& line, Panel which,
                        const std::vector<bool>* allowed) {
  FoldPairs out;
  const Vec2d d = line.direction / Norm(line.direction);
  const Vec2d left(-d.y, d.x);
  const auto& panel = m.garment.vertex_panel;
  auto pattern = [&](size_t i) { return Vec2d(m.rest[i].x, m.rest[i].z); };
  auto front = [&](size_t i) {
    return (panel[i] == which || panel[i] == Panel::kSeam) && (!allowed || (*allowed)[i]);
  };
  std::vector<int32_t> stationary_front;
  for (size_t i = 0; i < m.rest.size(); ++i) {
    if (line.Side(pattern(i)) < 0) {
      out.stationary.push_back(static_cast<int32_t>(i));
      if (front(i)) stationary_front.push_back(static_cast<int32_t>(i));
    }
  }
  for (size_t i = 0; i < m.rest.size(); ++i) {
    if (!front(i)) continue;
    const Vec2d p = pattern(i);
    const double side = line.Side(p);
    if (side <= 0) continue;
    const Vec2d image = p - left * (2 * side);
    int32_t best = -1;
    double best_d = m.mean_edge_m;
    for (int32_t j : stationary_front) {
      const double dist = Norm(pattern(j) - image);
      if (dist < best_d) {
        best_d = dist;
        best = j;
      }
    }
    if (best >= 0) out.pairs.push_back({static_cast<int32_t>(i), best});
  }
  return out;
}

std::vector<bool> TopExposedVertices(const std::vector<Vec3d>& x, double radius_m,
                                     double clearance_m) {
  // Bin vertices on a horizontal grid of `radius_m`, then compare with the 3 x 3 neighbourhood.
  const double cell = radius_m;
  double x0 = INFINITY, z0 = INFINITY, x1 = -INFINITY, z1 = -INFINITY;
  for (const Vec3d& p : x) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    z0 = std::min(z0, p.z);
    z1 = std::max(z1, p.z);
  }
  const int nx = static_cast<int>((x1 - x0) / cell) + 1,
            nz = static_cast<int>((z1 - z0) / cell) + 1;
  std::vector<std::vector<int32_t>> bins(static_cast<size_t>(nx) * nz);
  auto bin = [&](const Vec3d& p) {
    return std::make_pair(static_cast<int>((p.x - x0) / cell), static_cast<int>((p.z - z0) / cell));
  };
  for (size_t i = 0; i < x.size(); ++i) {
    const auto [bx, bz] = bin(x[i]);
    bins[static_cast<size_t>(bz) * nx + bx].push_back(static_cast<int32_t>(i));
  }
  std::vector<bool> top(x.size(), true);
  for (size_t i = 0; i < x.size(); ++i) {
    const auto [bx, bz] = bin(x[i]);
    for (int dz = -1; dz <= 1 && top[i]; ++dz) {
      for (int dx = -1; dx <= 1 && top[i]; ++dx) {
        const int cx = bx + dx, cz = bz + dz;
        if (cx < 0 || cz < 0 || cx >= nx || cz >= nz) continue;
        for (int32_t j : bins[static_cast<size_t>(cz) * nx + cx]) {
          if (x[j].y > x[i].y + clearance_m &&
              std::hypot(x[j].x - x[i].x, x[j].z - x[i].z) < radius_m) {
            top[i] = false;
            break;
          }
        }
      }
    }
  }
  return top;
}

double FoldPairDistance(const FoldPairs& fold, const std::vector<Vec3d>& x) {
  if (fold.pairs.empty()) return 0;
  double sum = 0;
  for (const auto& p : fold.pairs) sum += Norm(x[p[0]] - x[p[1]]);
  return sum / static_cast<double>(fold.pairs.size());
}

double StationaryDrift(const FoldPairs& fold, const std::vector<Vec3d>& before,
                       const std::vector<Vec3d>& after) {
  if (fold.stationary.empty()) return 0;
  double sum = 0;
  for (int32_t i : fold.stationary) sum += Norm(after[i] - before[i]);
  return sum / static_cast<double>(fold.stationary.size());
}

Vec2d FoldPairFit::Apply(const Vec2d& p) const {
  return Motion2{moving_centroid, moving_centroid + translation, angle_rad}.Apply(p);
}

FoldPairFit FitFoldPairs(const FoldPairs& fold, const std::vector<Vec3d>& x) {
  FoldPairFit fit;
  if (fold.pairs.empty()) return fit;
  std::vector<Vec2d> moving, partner;
  for (const auto& p : fold.pairs) {
    moving.emplace_back(x[p[0]].x, x[p[0]].z);
    partner.emplace_back(x[p[1]].x, x[p[1]].z);
  }
  const Motion2 m = FitMotion2(moving, partner);
  fit.moving_centroid = m.from;
  fit.translation = m.to - m.from;
  fit.angle_rad = m.angle;
  double sum = 0;
  for (size_t i = 0; i < moving.size(); ++i) {
    const Vec2d q = m.Apply(moving[i]);
    const Vec3d& a = x[fold.pairs[i][0]];
    sum += Norm(x[fold.pairs[i][1]] - Vec3d(q.x, a.y, q.y));
  }
  fit.residual_m = sum / static_cast<double>(moving.size());
  return fit;
}

}  // namespace vrg
