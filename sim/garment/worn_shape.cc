#include "sim/garment/worn_shape.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace vrg {
namespace {

struct Edge {
  int32_t a, b;
  double rest;  // flat length (m)
};

std::vector<Edge> UniqueEdges(const std::vector<Vec3d>& x,
                              const std::vector<std::array<int32_t, 3>>& faces) {
  std::vector<std::array<int32_t, 2>> pairs;
  pairs.reserve(3 * faces.size());
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      pairs.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<Edge> edges;
  edges.reserve(pairs.size());
  for (const auto& p : pairs) edges.push_back({p[0], p[1], Norm(x[p[1]] - x[p[0]])});
  return edges;
}

// Per vertex: -1 on the front layer (its faces face -y), +1 on the back, 0 on a fold (a seam:
// faces of both layers meet there).
std::vector<int> LayerSides(const std::vector<Vec3d>& x,
                            const std::vector<std::array<int32_t, 3>>& faces) {
  std::vector<uint8_t> front(x.size(), 0), back(x.size(), 0);
  for (const auto& f : faces) {
    const double ny = Cross(x[f[1]] - x[f[0]], x[f[2]] - x[f[0]]).y;
    for (int32_t v : f) (ny < 0 ? front : back)[v] = 1;
  }
  std::vector<int> side(x.size());
  for (size_t i = 0; i < x.size(); ++i) side[i] = front[i] && back[i] ? 0 : (front[i] ? -1 : 1);
  return side;
}

// A vertex of a connected piece of the mesh that has no seam (no fold between its layers), or -1:
// such a piece cannot be inflated (its Poisson problem has no boundary condition).
int32_t VertexOfAPieceWithoutASeam(size_t n, const std::vector<Edge>& edges,
                                   const std::vector<int>& side) {
  std::vector<int32_t> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = static_cast<int32_t>(i);
  auto find = [&](int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Edge& e : edges) parent[find(e.a)] = find(e.b);
  std::vector<uint8_t> has_seam(n, 0), used(n, 0);
  for (const Edge& e : edges) used[e.a] = used[e.b] = 1;
  for (size_t i = 0; i < n; ++i) {
    if (side[i] == 0) has_seam[find(static_cast<int32_t>(i))] = 1;
  }
  for (size_t i = 0; i < n; ++i) {
    if (used[i] && !has_seam[find(static_cast<int32_t>(i))]) return static_cast<int32_t>(i);
  }
  return -1;
}

// The pressure field h of an inflated membrane: -laplace(h) = 1 over the flat mesh (cotangent
// weights, lumped areas), h = 0 on the folds, free at the openings. Across a strip of half width w
// between two folds h = (w^2 - s^2) / 2, so sqrt(2 h) is a half circle of radius w.
StatusOr<std::vector<double>> PressureField(const std::vector<Vec3d>& x,
                                            const std::vector<std::array<int32_t, 3>>& faces,
                                            const std::vector<int>& side) {
  const int n = static_cast<int>(x.size());
  if (std::count(side.begin(), side.end(), 0) == 0)
    return Status::InvalidArgument(
        "worn shape: no seam joins a front layer (faces facing -y) to a back one (+y); a flat "
        "pattern lies in the x-z plane, front at y < 0");
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (const auto& f : faces) {
    const double area = 0.5 * Norm(Cross(x[f[1]] - x[f[0]], x[f[2]] - x[f[0]]));
    for (int k = 0; k < 3; ++k) {
      const int32_t i = f[k], j = f[(k + 1) % 3], o = f[(k + 2) % 3];
      const Vec3d u = x[i] - x[o], v = x[j] - x[o];
      const double cot = std::max(0.0, Dot(u, v) / std::max(Norm(Cross(u, v)), 1e-300));
      t.emplace_back(i, i, 0.5 * cot), t.emplace_back(j, j, 0.5 * cot);
      t.emplace_back(i, j, -0.5 * cot), t.emplace_back(j, i, -0.5 * cot);
      rhs[f[k]] += area / 3;
    }
  }
  // Folds: identity rows and columns with h = 0.
  std::vector<Eigen::Triplet<double>> kept;
  kept.reserve(t.size() + n);
  for (const auto& e : t) {
    if (side[e.row()] != 0 && side[e.col()] != 0) kept.push_back(e);
  }
  for (int i = 0; i < n; ++i) {
    if (side[i] == 0) kept.emplace_back(i, i, 1.0), rhs[i] = 0;
  }
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(kept.begin(), kept.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(k);
  if (solver.info() != Eigen::Success)
    return Status::InvalidArgument(
        "worn shape: the garment has a layer that no seam holds (cannot inflate it)");
  const Eigen::VectorXd h = solver.solve(rhs);
  if (!h.allFinite())
    return Status::InvalidArgument(
        "worn shape: a part of the garment is not joined to any seam (cannot inflate it)");
  return std::vector<double>(h.data(), h.data() + n);
}

// A smooth min(d, limit): d for d << limit, towards limit for d >> limit.
double SoftLimit(double d, double limit) {
  if (limit <= 0) return d;
  const double r = d / limit;
  return d / std::sqrt(std::sqrt(1 + r * r * r * r));
}

// One Gauss-Seidel sweep, forwards or backwards: every edge longer than its flat length is
// shortened to it, both ends moving equally; a shorter one is lengthened by `compression` of the
// difference.
void ProjectEdges(const std::vector<Edge>& edges, double compression, bool backwards,
                  std::vector<Vec3d>* x) {
  const size_t n = edges.size();
  for (size_t k = 0; k < n; ++k) {
    const Edge& e = edges[backwards ? n - 1 - k : k];
    const Vec3d d = (*x)[e.b] - (*x)[e.a];
    const double len = Norm(d);
    if (!(len > 0)) continue;
    const double w = len > e.rest ? 1.0 : compression;
    const Vec3d move = d * (0.5 * w * (len - e.rest) / len);
    (*x)[e.a] += move;
    (*x)[e.b] = (*x)[e.b] - move;
  }
}

}  // namespace

Status WornShapeOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOptionRange("WornShapeOptions.depth_scale", depth_scale, 0.05, 2.0));
  VRG_RETURN_IF_ERROR(CheckOptionRange("WornShapeOptions.sweeps", sweeps, 0, 100000));
  VRG_RETURN_IF_ERROR(CheckOptionRange("WornShapeOptions.compression", compression, 0.0, 1.0));
  return CheckOptionRange("WornShapeOptions.body_half_depth_m", body_half_depth_m, 0.0, 1.0);
}

StatusOr<std::vector<Vec3f>> MakeWornShape(const std::vector<Vec3f>& flat,
                                           const std::vector<std::array<int32_t, 3>>& faces,
                                           const WornShapeOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  std::vector<Vec3d> x;
  x.reserve(flat.size());
  for (const Vec3f& p : flat) x.push_back(ToDouble(p));
  for (const auto& f : faces) {
    for (int32_t v : f) {
      if (v < 0 || v >= static_cast<int32_t>(x.size()))
        return Status::InvalidArgument("worn shape: face index " + std::to_string(v) +
                                       " out of range");
    }
  }
  if (x.size() > static_cast<size_t>(kMaxWornShapeVertices))
    return Status::InvalidArgument("worn shape: " + std::to_string(x.size()) +
                                   " vertices, more than the " +
                                   std::to_string(kMaxWornShapeVertices) + " it is made for");
  const std::vector<Edge> edges = UniqueEdges(x, faces);
  const std::vector<int> side = LayerSides(x, faces);
  const int32_t lone = VertexOfAPieceWithoutASeam(x.size(), edges, side);
  if (lone >= 0 && std::count(side.begin(), side.end(), 0) > 0)
    return Status::InvalidArgument("worn shape: the piece of the mesh around vertex " +
                                   std::to_string(lone) +
                                   " has no seam joining a front layer to a back one");
  VRG_ASSIGN_OR_RETURN(const std::vector<double> h, PressureField(x, faces, side));
  // Inflate: each layer moves out to the half circle over its pressure field, scaled to a round
  // tube's depth and limited by the body; then the projections make it isometric again.
  for (size_t i = 0; i < x.size(); ++i) {
    const double d = options.depth_scale * std::sqrt(2 * std::max(h[i], 0.0));
    x[i].y = side[i] * SoftLimit(d, options.body_half_depth_m);
  }
  // Gauss-Seidel needs sweeps in proportion to the squared diameter in edges, that is, the count.
  const int64_t sweeps = static_cast<int64_t>(
      std::llround(options.sweeps * std::max(1.0, static_cast<double>(x.size()) / 2000)));
  for (int64_t s = 0; s < sweeps; ++s) ProjectEdges(edges, options.compression, s % 2, &x);

  std::vector<Vec3f> worn;
  worn.reserve(x.size());
  for (const Vec3d& p : x) worn.push_back(ToFloat(p));
  return worn;
}

}  // namespace vrg
