#include "validation/mesh_tracker.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "validation/point_grid.h"

namespace vrg {
namespace {

struct Location {
  int32_t tri = 0;
  Vec3d w;  // barycentric weights
};

// Closest surface locations on a triangle mesh: the nearest vertex (PointGrid), then the closest
// point over the triangles around it.
class SurfaceLocator {
 public:
  void Build(const std::vector<Vec3d>& v, const std::vector<int32_t>& faces, double cell) {
    v_ = &v;
    f_ = &faces;
    vf_.resize(v.size());
    for (size_t i = 0; i < v.size(); ++i) vf_[i] = ToFloat(v[i]);
    grid_ = std::make_unique<PointGrid>(vf_, cell);
    if (vertex_faces_.size() != v.size()) {
      vertex_faces_.assign(v.size(), {});
      for (size_t t = 0; t < faces.size() / 3; ++t) {
        for (int k = 0; k < 3; ++k)
          vertex_faces_[faces[3 * t + k]].push_back(static_cast<int32_t>(t));
      }
    }
  }
  Location Locate(const Vec3d& p) const {
    const int32_t best_v = grid_->Nearest(ToFloat(p));
    Location loc;
    double best_t = INFINITY;
    for (int32_t t : vertex_faces_[best_v]) {
      const std::vector<int32_t>& f = *f_;
      Vec3d w;
      const Vec3d q =
          ClosestPointOnTriangle(p, (*v_)[f[3 * t]], (*v_)[f[3 * t + 1]], (*v_)[f[3 * t + 2]], &w);
      const double d = Norm(q - p);
      if (d < best_t) best_t = d, loc.tri = t, loc.w = w;
    }
    return loc;
  }

 private:
  const std::vector<Vec3d>* v_ = nullptr;
  const std::vector<int32_t>* f_ = nullptr;
  std::vector<Vec3f> vf_;
  std::unique_ptr<PointGrid> grid_;
  std::vector<std::vector<int32_t>> vertex_faces_;
};

// Umeyama: s, R, t minimising sum |s R a_i + t - b_i|^2 (3x3 SVD by Jacobi on A^T A).
struct Similarity {
  double s = 1;
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3d t;
  Vec3d operator()(const Vec3d& p) const {
    return Vec3d(r[0] * p.x + r[1] * p.y + r[2] * p.z, r[3] * p.x + r[4] * p.y + r[5] * p.z,
                 r[6] * p.x + r[7] * p.y + r[8] * p.z) *
               s +
           t;
  }
};

void Jacobi3(double a[9], double v[9], double d[3]) {
  for (int i = 0; i < 9; ++i) v[i] = (i % 4 == 0) ? 1 : 0;
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = std::abs(a[1]) + std::abs(a[2]) + std::abs(a[5]);
    if (off < 1e-18) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double apq = a[3 * p + q];
        if (std::abs(apq) < 1e-30) continue;
        const double theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // A = J^T A J
          const double akp = a[3 * k + p], akq = a[3 * k + q];
          a[3 * k + p] = c * akp - sn * akq;
          a[3 * k + q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[3 * p + k], aqk = a[3 * q + k];
          a[3 * p + k] = c * apk - sn * aqk;
          a[3 * q + k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[3 * k + p], vkq = v[3 * k + q];
          v[3 * k + p] = c * vkp - sn * vkq;
          v[3 * k + q] = sn * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i) d[i] = a[4 * i];
}

Similarity Umeyama(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b) {
  Similarity out;
  const double n = static_cast<double>(a.size());
  if (a.size() < 3) return out;
  Vec3d ma(0, 0, 0), mb(0, 0, 0);
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma = ma / n, mb = mb / n;
  double cov[9] = {}, var_a = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3d x = a[i] - ma, y = b[i] - mb;
    const double xs[3] = {x.x, x.y, x.z}, ys[3] = {y.x, y.y, y.z};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov[3 * r + c] += ys[r] * xs[c] / n;  // Sigma_ba
    var_a += Dot(x, x) / n;
  }
  // SVD of cov via eigen-decomposition of cov^T cov: cov = U S V^T.
  double ata[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      ata[3 * r + c] = 0;
      for (int k = 0; k < 3; ++k) ata[3 * r + c] += cov[3 * k + r] * cov[3 * k + c];
    }
  double V[9], ev[3];
  Jacobi3(ata, V, ev);
  double U[9], sv[3];
  for (int j = 0; j < 3; ++j) {
    sv[j] = std::sqrt(std::max(ev[j], 0.0));
    for (int r = 0; r < 3; ++r) {
      double x = 0;
      for (int k = 0; k < 3; ++k) x += cov[3 * r + k] * V[3 * k + j];
      U[3 * r + j] = sv[j] > 1e-12 ? x / sv[j] : 0;
    }
  }
  // Degenerate (flat) data: complete U's null column as the cross product of the others.
  int small = std::min_element(sv, sv + 3) - sv;
  if (sv[small] < 1e-9 * std::max({sv[0], sv[1], sv[2], 1e-30})) {
    const int a0 = (small + 1) % 3, a1 = (small + 2) % 3;
    const Vec3d u0(U[a0], U[3 + a0], U[6 + a0]), u1(U[a1], U[3 + a1], U[6 + a1]);
    const Vec3d c = Cross(u0, u1);
    U[small] = c.x, U[3 + small] = c.y, U[6 + small] = c.z;
  }
  // R = U D V^T with D fixing the determinant.
  double det_u = U[0] * (U[4] * U[8] - U[5] * U[7]) - U[1] * (U[3] * U[8] - U[5] * U[6]) +
                 U[2] * (U[3] * U[7] - U[4] * U[6]);
  double det_v = V[0] * (V[4] * V[8] - V[5] * V[7]) - V[1] * (V[3] * V[8] - V[5] * V[6]) +
                 V[2] * (V[3] * V[7] - V[4] * V[6]);
  double dd[3] = {1, 1, 1};
  if (det_u * det_v < 0) dd[small] = -1;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double x = 0;
      for (int k = 0; k < 3; ++k) x += U[3 * r + k] * dd[k] * V[3 * c + k];
      out.r[r * 3 + c] = x;
    }
  double trace = 0;
  for (int k = 0; k < 3; ++k) trace += sv[k] * dd[k];
  out.s = var_a > 0 ? trace / var_a : 1;
  out.t = mb - Similarity{out.s,
                          {out.r[0], out.r[1], out.r[2], out.r[3], out.r[4], out.r[5], out.r[6],
                           out.r[7], out.r[8]},
                          Vec3d(0, 0, 0)}(ma);
  return out;
}

class MeshTracker : public Tracker {
 public:
  explicit MeshTracker(const MeshTrackerOptions& o) : o_(o) {}

  void SetCanonicalMesh(const std::vector<Vec3f>& nocs,
                        const std::vector<int32_t>& faces) override {
    nocs_.clear();
    for (const Vec3f& p : nocs) nocs_.push_back(ToDouble(p));
    faces_ = faces;
    edges_.clear();
    for (size_t t = 0; t + 2 < faces.size(); t += 3) {
      for (int k = 0; k < 3; ++k) {
        int32_t a = faces[t + k], b = faces[t + (k + 1) % 3];
        if (a > b) std::swap(a, b);
        edges_.push_back({a, b});
      }
    }
    std::sort(edges_.begin(), edges_.end());
    edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
    neighbours_.assign(nocs_.size(), {});
    for (const auto& e : edges_) {
      neighbours_[e[0]].push_back(e[1]);
      neighbours_[e[1]].push_back(e[0]);
    }
    nocs_locator_.Build(nocs_, faces_, 0.04);
  }

  void Init(const TrackFrame& first, const std::vector<Vec3f>& first_nocs,
            const std::vector<Vec3f>& query) override {
    query_loc_.clear();
    for (const Vec3f& q : query) query_loc_.push_back(nocs_locator_.Locate(ToDouble(q)));
    // Correspondences from the given NOCS; a similarity from NOCS to task space as the start.
    std::vector<Location> loc;
    std::vector<Vec3d> a, b;
    for (size_t i = 0; i < first.points.size(); ++i) {
      const Location l = nocs_locator_.Locate(ToDouble(first_nocs[i]));
      loc.push_back(l);
      a.push_back(At(nocs_, l));
      b.push_back(ToDouble(first.points[i]));
    }
    const Similarity s = Umeyama(a, b);
    x_.resize(nocs_.size());
    for (size_t i = 0; i < nocs_.size(); ++i) x_[i] = s(nocs_[i]);
    rotations_.assign(nocs_.size(), Identity());
    Solve(loc, first.points, x_);
    x_prev_ = x_;
  }

  TrackPrediction Track(const TrackFrame& next) override {
    TrackPrediction p;
    std::vector<Location> loc(next.points.size());
    const std::vector<Vec3d> reference = x_;
    if (o_.predict_velocity) {
      for (size_t i = 0; i < x_.size(); ++i) x_[i] += (reference[i] - x_prev_[i]) * 0.5;
    }
    rotations_.assign(nocs_.size(), Identity());
    for (int round = 0; round < o_.rounds; ++round) {
      locator_.Build(x_, faces_, 0.03);
      for (size_t i = 0; i < next.points.size(); ++i)
        loc[i] = locator_.Locate(ToDouble(next.points[i]));
      if (o_.arap) FitRotations(reference);
      const std::vector<Vec3d> before = x_;
      Solve(loc, next.points, reference);
      double moved = 0;  // converged when no vertex moved more than converged_m this round
      for (size_t i = 0; i < x_.size(); ++i) moved = std::max(moved, Norm(x_[i] - before[i]));
      if (moved < o_.converged_m) break;
    }
    p.nocs.resize(next.points.size());
    for (size_t i = 0; i < loc.size(); ++i) p.nocs[i] = ToFloat(At(nocs_, loc[i]));
    p.surface.resize(query_loc_.size());
    for (size_t q = 0; q < query_loc_.size(); ++q) p.surface[q] = ToFloat(At(x_, query_loc_[q]));
    // Query points in view: read out at the observed points instead (the fit is smooth).
    if (o_.visible_readout_nocs > 0) {
      const PointGrid g(p.nocs, 0.04);
      for (size_t q = 0; q < query_loc_.size(); ++q) {
        const Vec3f qn = ToFloat(At(nocs_, query_loc_[q]));
        int32_t nn[8];
        const int n = g.KNearest(qn, 4, nn);
        if (n < 4 || Norm(ToDouble(p.nocs[nn[n - 1]] - qn)) > o_.visible_readout_nocs) continue;
        Vec3f s(0, 0, 0);
        for (int k = 0; k < n; ++k) s += next.points[nn[k]];
        p.surface[q] = s / static_cast<float>(n);
      }
    }
    x_prev_ = reference;
    return p;
  }

 private:
  struct Mat3 {
    double m[9];
  };
  static Mat3 Identity() { return {{1, 0, 0, 0, 1, 0, 0, 0, 1}}; }

  Vec3d At(const std::vector<Vec3d>& v, const Location& l) const {
    return v[faces_[3 * l.tri]] * l.w.x + v[faces_[3 * l.tri + 1]] * l.w.y +
           v[faces_[3 * l.tri + 2]] * l.w.z;
  }

  // As-rigid-as-possible: per vertex, the rotation that best maps its reference edges onto the
  // current ones (Umeyama without scale on the 1-ring).
  void FitRotations(const std::vector<Vec3d>& ref) {
    std::vector<Vec3d> a, b;
    for (size_t i = 0; i < x_.size(); ++i) {
      a.clear(), b.clear();
      a.push_back(Vec3d(0, 0, 0)), b.push_back(Vec3d(0, 0, 0));
      for (int32_t j : neighbours_[i]) a.push_back(ref[j] - ref[i]), b.push_back(x_[j] - x_[i]);
      if (a.size() < 3) continue;
      const Similarity s = Umeyama(a, b);
      std::copy(s.r, s.r + 9, rotations_[i].m);
    }
  }
  static Vec3d Mul(const Mat3& r, const Vec3d& p) {
    return Vec3d(r.m[0] * p.x + r.m[1] * p.y + r.m[2] * p.z,
                 r.m[3] * p.x + r.m[4] * p.y + r.m[5] * p.z,
                 r.m[6] * p.x + r.m[7] * p.y + r.m[8] * p.z);
  }

  // min sum_c |B_c X - p_c|^2 + lambda sum_e |(X_i - X_j) - Rbar_e (R_i - R_j)|^2, CG from x_,
  // Rbar_e the mean of the edge's vertex rotations (identity unless ARAP).
  void Solve(const std::vector<Location>& loc, const std::vector<Vec3f>& pts,
             const std::vector<Vec3d>& ref) {
    const double lambda = o_.lambda;
    const size_t n = x_.size();
    // Right-hand side b = B^T p + lambda L R; operator A x = B^T B x + lambda L x.
    std::vector<Vec3d> rhs(n, Vec3d(0, 0, 0));
    for (size_t c = 0; c < loc.size(); ++c) {
      const Vec3d p = ToDouble(pts[c]);
      for (int k = 0; k < 3; ++k) rhs[faces_[3 * loc[c].tri + k]] += p * (&loc[c].w.x)[k];
    }
    for (const auto& e : edges_) {
      const Vec3d d0 = ref[e[0]] - ref[e[1]];
      const Vec3d d = (Mul(rotations_[e[0]], d0) + Mul(rotations_[e[1]], d0)) * (0.5 * lambda);
      rhs[e[0]] += d;
      rhs[e[1]] += -d;
    }
    auto laplacian = [&](const std::vector<Vec3d>& v, std::vector<Vec3d>* out, double scale) {
      for (const auto& e : edges_) {
        const Vec3d d = (v[e[0]] - v[e[1]]) * scale;
        (*out)[e[0]] += d;
        (*out)[e[1]] += -d;
      }
    };
    auto apply = [&](const std::vector<Vec3d>& v, std::vector<Vec3d>* out) {
      out->assign(n, Vec3d(0, 0, 0));
      for (size_t c = 0; c < loc.size(); ++c) {
        const Vec3d bx = At(v, loc[c]);
        for (int k = 0; k < 3; ++k) (*out)[faces_[3 * loc[c].tri + k]] += bx * (&loc[c].w.x)[k];
      }
      laplacian(v, out, lambda);
    };
    std::vector<Vec3d> r(n), p(n), ap(n);
    apply(x_, &ap);
    double rr = 0;
    for (size_t i = 0; i < n; ++i) {
      r[i] = rhs[i] - ap[i];
      p[i] = r[i];
      rr += Dot(r[i], r[i]);
    }
    for (int it = 0; it < o_.cg_iterations && rr > 1e-14; ++it) {
      apply(p, &ap);
      double pap = 0;
      for (size_t i = 0; i < n; ++i) pap += Dot(p[i], ap[i]);
      if (pap <= 0) break;
      const double alpha = rr / pap;
      double rr_new = 0;
      for (size_t i = 0; i < n; ++i) {
        x_[i] += p[i] * alpha;
        r[i] += ap[i] * -alpha;
        rr_new += Dot(r[i], r[i]);
      }
      const double beta = rr_new / rr;
      rr = rr_new;
      for (size_t i = 0; i < n; ++i) p[i] = r[i] + p[i] * beta;
    }
  }

  MeshTrackerOptions o_;
  std::vector<Vec3d> nocs_, x_, x_prev_;
  std::vector<int32_t> faces_;
  std::vector<std::array<int32_t, 2>> edges_;
  std::vector<std::vector<int32_t>> neighbours_;
  std::vector<Mat3> rotations_;
  SurfaceLocator nocs_locator_, locator_;
  std::vector<Location> query_loc_;
};

}  // namespace

std::unique_ptr<Tracker> MakeMeshTracker(const MeshTrackerOptions& options) {
  return std::make_unique<MeshTracker>(options);
}

}  // namespace vrg
