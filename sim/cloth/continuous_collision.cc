#include "sim/cloth/continuous_collision.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "core/rigid3.h"
#include "sim/cloth/self_collision.h"  // ClosestPointBarycentric

namespace vrg {
namespace {

constexpr int kBisections = 48;
// Swept boxes are padded by this much beyond the contact tolerance (m): rounding in the box
// arithmetic is far below it.
constexpr double kBoxPad = 2 * ContinuousCollision::kContactTolerance;

using FBox = NormalConeBvh::FBox;

// A swept box in float, padded by kBoxPad (float's rounding near the table, ~1e-7 m, is far
// below it).
template <size_t N>
FBox SweptBox(const std::array<int32_t, N>& ids, const Vec3d* x0, const Vec3d* x1) {
  double b[6] = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
  for (int32_t i : ids) {
    for (int k = 0; k < 3; ++k) {
      b[k] = std::min({b[k], x0[i][k], x1[i][k]});
      b[k + 3] = std::max({b[k + 3], x0[i][k], x1[i][k]});
    }
  }
  FBox f;
  for (int k = 0; k < 3; ++k) {
    f[k] = static_cast<float>(b[k] - kBoxPad);
    f[k + 3] = static_cast<float>(b[k + 3] + kBoxPad);
  }
  return f;
}

// The relative vectors r_k(t) = a_k + t b_k of a pair, and the cubic det[r1 r2 r3] in t.
struct Cubic {
  double c[4];      // coefficients of 1, t, t^2, t^3
  double rounding;  // a bound on the rounding of its values
  double operator()(double t) const { return ((c[3] * t + c[2]) * t + c[1]) * t + c[0]; }
};

Cubic Coplanarity(const std::array<Vec3d, 3>& a, const std::array<Vec3d, 3>& b) {
  const Vec3d a12 = Cross(a[0], a[1]);
  const Vec3d m12 = Cross(b[0], a[1]) + Cross(a[0], b[1]);
  const Vec3d b12 = Cross(b[0], b[1]);
  Cubic q;
  q.c[0] = Dot(a12, a[2]);
  q.c[1] = Dot(m12, a[2]) + Dot(a12, b[2]);
  q.c[2] = Dot(b12, a[2]) + Dot(m12, b[2]);
  q.c[3] = Dot(b12, b[2]);
  double scale = 1;
  for (int k = 0; k < 3; ++k) scale *= Norm(a[k]) + Norm(b[k]);
  q.rounding = 64 * DBL_EPSILON * scale;
  return q;
}

// The times in [0, 1] at which the cubic may vanish, ascending, into `t`; their count (<= 5).
// None when its Bernstein coefficients on [0, 1] all have one sign beyond rounding; [0.5, 1] when
// it vanishes throughout (the points stay coplanar).
int CoplanarTimes(const Cubic& q, double t[5]) {
  const double e = q.rounding;
  const double b0 = q.c[0], b1 = q.c[0] + q.c[1] / 3, b2 = q.c[0] + (2 * q.c[1] + q.c[2]) / 3,
               b3 = q.c[0] + q.c[1] + q.c[2] + q.c[3];
  if ((b0 > e && b1 > e && b2 > e && b3 > e) || (b0 < -e && b1 < -e && b2 < -e && b3 < -e)) {
    return 0;
  }
  if (std::abs(b0) <= e && std::abs(b1) <= e && std::abs(b2) <= e && std::abs(b3) <= e) {
    t[0] = 0.5;
    t[1] = 1;
    return 2;
  }
  // Split [0, 1] where the derivative c1 + 2 c2 t + 3 c3 t^2 vanishes: q is monotone in between.
  double split[4] = {0, 0, 0, 1};
  int n = 1;
  const double qa = 3 * q.c[3], qb = 2 * q.c[2], qc = q.c[1];
  if (std::abs(qa) > 1e-300) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      const double r0 = (-qb - s) / (2 * qa), r1 = (-qb + s) / (2 * qa);
      for (double r : {std::min(r0, r1), std::max(r0, r1)}) {
        if (r > 0 && r < 1) split[n++] = r;
      }
    }
  } else if (std::abs(qb) > 1e-300) {
    const double r = -qc / qb;
    if (r > 0 && r < 1) split[n++] = r;
  }
  split[n++] = 1;
  int count = 0;
  for (int i = 0; i + 1 < n; ++i) {
    double lo = split[i], hi = split[i + 1];
    double flo = q(lo), fhi = q(hi);
    if (std::abs(flo) <= e) {
      if (count == 0 || t[count - 1] < lo) t[count++] = lo;
      continue;
    }
    if (std::abs(fhi) <= e) {
      t[count++] = hi;
      continue;
    }
    if ((flo > 0) == (fhi > 0)) continue;
    for (int it = 0; it < kBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double fm = q(mid);
      if ((fm > 0) == (flo > 0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    t[count++] = hi;
  }
  return count;
}

Vec3d Lerp(const Vec3d& a, const Vec3d& b, double t) { return a + (b - a) * t; }

// Closest points of segments (p, q) and (r, s): parameters along each (Ericson 5.1.9).
void ClosestSegmentParams(const Vec3d& p, const Vec3d& q, const Vec3d& r, const Vec3d& s,
                          double* s1, double* s2) {
  const Vec3d d1 = q - p, d2 = s - r, w = p - r;
  const double a = Dot(d1, d1), e = Dot(d2, d2), f = Dot(d2, w);
  double u = 0, v = 0;
  if (a <= 1e-30 && e <= 1e-30) {
  } else if (a <= 1e-30) {
    v = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = Dot(d1, w);
    if (e <= 1e-30) {
      u = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = Dot(d1, d2), denom = a * e - b * b;
      u = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      v = (b * u + f) / e;
      if (v < 0) {
        v = 0;
        u = std::clamp(-c / a, 0.0, 1.0);
      } else if (v > 1) {
        v = 1;
        u = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *s1 = u;
  *s2 = v;
}

// The earliest coplanar time at which the pair is in contact, or -1; the contact's weights
// (relative position = sum w_k x_k) and unoriented normal at that time.
struct PairHit {
  double t = -1;
  std::array<double, 4> weight{};
  Vec3d normal;
};

// The earliest root of the pair's coplanarity cubic at which `contact_at(positions, &hit)` finds
// its points in contact (filling the weights and the normal). `rel0` are the relative vectors
// r1, r2, r3 at the start, `rel1` at the end.
template <typename ContactAt>
PairHit EarliestContact(const std::array<Vec3d, 4>& x0, const std::array<Vec3d, 4>& x1,
                        const std::array<Vec3d, 3>& rel0, const std::array<Vec3d, 3>& rel1,
                        ContactAt&& contact_at) {
  const std::array<Vec3d, 3> change = {rel1[0] - rel0[0], rel1[1] - rel0[1], rel1[2] - rel0[2]};
  double times[5];
  const int n = CoplanarTimes(Coplanarity(rel0, change), times);
  for (int i = 0; i < n; ++i) {
    std::array<Vec3d, 4> y;
    for (int k = 0; k < 4; ++k) y[k] = Lerp(x0[k], x1[k], times[i]);
    PairHit hit;
    if (contact_at(y, &hit)) {
      hit.t = times[i];
      return hit;
    }
  }
  return PairHit{};
}

// Points p, a, b, c: r1 = b - a, r2 = c - a, r3 = p - a.
PairHit VertexTriangleHit(const std::array<Vec3d, 4>& x0, const std::array<Vec3d, 4>& x1) {
  const auto rel = [](const std::array<Vec3d, 4>& x) {
    return std::array<Vec3d, 3>{x[2] - x[1], x[3] - x[1], x[0] - x[1]};
  };
  return EarliestContact(x0, x1, rel(x0), rel(x1), [](const std::array<Vec3d, 4>& y, PairHit* h) {
    const Vec3d w = ClosestPointBarycentric(y[0], y[1], y[2], y[3]);
    const Vec3d closest = y[1] * w.x + y[2] * w.y + y[3] * w.z;
    if (Norm(y[0] - closest) >= ContinuousCollision::kContactTolerance) return false;
    h->weight = {1, -w.x, -w.y, -w.z};
    h->normal = Cross(y[2] - y[1], y[3] - y[1]);
    return true;
  });
}

// Segments (p, q) and (r, s): r1 = q - p, r2 = s - r, r3 = r - p.
PairHit EdgeEdgeHit(const std::array<Vec3d, 4>& x0, const std::array<Vec3d, 4>& x1) {
  const auto rel = [](const std::array<Vec3d, 4>& x) {
    return std::array<Vec3d, 3>{x[1] - x[0], x[3] - x[2], x[2] - x[0]};
  };
  return EarliestContact(x0, x1, rel(x0), rel(x1), [](const std::array<Vec3d, 4>& y, PairHit* h) {
    double s1, s2;
    ClosestSegmentParams(y[0], y[1], y[2], y[3], &s1, &s2);
    if (Norm(Lerp(y[0], y[1], s1) - Lerp(y[2], y[3], s2)) >=
        ContinuousCollision::kContactTolerance) {
      return false;
    }
    h->weight = {1 - s1, s1, -(1 - s2), -s2};
    h->normal = Cross(y[1] - y[0], y[3] - y[2]);
    return true;
  });
}

// The normal of a hit, unit and pointing to the side the pair started on (relative position
// sum w_k x0_k), or away from the direction it approached in if it started in contact.
Vec3d OrientedNormal(const PairHit& hit, const std::array<Vec3d, 4>& x0,
                     const std::array<Vec3d, 4>& x1) {
  Vec3d rel0(0, 0, 0), rel1(0, 0, 0);
  for (int k = 0; k < 4; ++k) {
    rel0 += x0[k] * hit.weight[k];
    rel1 += x1[k] * hit.weight[k];
  }
  Vec3d n = hit.normal;
  if (!(Norm(n) > 1e-20)) n = rel0;  // degenerate (parallel edges, sliver): along the gap
  if (!(Norm(n) > 1e-20)) n = rel0 - rel1;
  if (!(Norm(n) > 1e-20)) n = Vec3d(0, 1, 0);
  n = Normalized(n);
  const double side0 = Dot(n, rel0);
  const double side = side0 != 0 ? side0 : -Dot(n, rel1 - rel0);
  return side < 0 ? -n : n;
}

// Solves m x = b for a symmetric positive definite 3x3 m (Cramer's rule).
Vec3d Solve3(const double m[3][3], const Vec3d& b) {
  const auto det3 = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double det = det3(m);
  Vec3d x(0, 0, 0);
  for (int c = 0; c < 3; ++c) {
    double a[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) a[r][k] = k == c ? b[r] : m[r][k];
    }
    x[c] = det3(a) / det;
  }
  return x;
}

}  // namespace

// Horn 1987: the rotation is the eigenvector of the largest eigenvalue of a symmetric 4x4 matrix
// built from the cross-covariance, found by powers of it shifted to be positive definite.
Rigid3d BestRigidMotion(const std::vector<Vec3d>& from, const std::vector<Vec3d>& to) {
  const size_t n = from.size();
  Vec3d c0(0, 0, 0), c1(0, 0, 0);
  for (size_t k = 0; k < n; ++k) {
    c0 += from[k];
    c1 += to[k];
  }
  c0 = c0 / static_cast<double>(n);
  c1 = c1 / static_cast<double>(n);
  double s[3][3] = {};
  double scale = 0;
  for (size_t k = 0; k < n; ++k) {
    const Vec3d a = from[k] - c0, b = to[k] - c1;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) s[i][j] += a[i] * b[j];
    }
    scale += Dot(a, a) + Dot(b, b);
  }
  const double sxx = s[0][0], sxy = s[0][1], sxz = s[0][2], syx = s[1][0], syy = s[1][1],
               syz = s[1][2], szx = s[2][0], szy = s[2][1], szz = s[2][2];
  const double m[4][4] = {{sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
                          {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
                          {szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy},
                          {sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz}};
  // (m + scale I)^(2^16) by repeated squaring (normalised): its columns all point along the
  // largest eigenvector unless they are orthogonal to it, so the longest column is taken.
  double a[4][4];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) a[i][j] = m[i][j] + (i == j ? scale : 0.0);
  }
  for (int it = 0; it < 16 && scale > 0; ++it) {
    double b[4][4] = {};
    double norm = 0;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        for (int k = 0; k < 4; ++k) b[i][j] += a[i][k] * a[k][j];
        norm = std::max(norm, std::abs(b[i][j]));
      }
    }
    if (!(norm > 0)) break;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) a[i][j] = b[i][j] / norm;
    }
  }
  int best = 0;
  double best_norm = -1;
  for (int j = 0; j < 4; ++j) {
    const double n2 = a[0][j] * a[0][j] + a[1][j] * a[1][j] + a[2][j] * a[2][j] + a[3][j] * a[3][j];
    if (n2 > best_norm) best_norm = n2, best = j;
  }
  double q[4] = {1, 0, 0, 0};
  if (best_norm > 0) {
    for (int i = 0; i < 4; ++i) q[i] = a[i][best];
  }
  Rigid3d t;
  t.rotation = Quatd{q[0], q[1], q[2], q[3]}.Normalized();
  t.translation = c1 - t.rotation.Rotate(c0);
  return t;
}

namespace {

// The rigid motion over a substep with the linear and angular momentum of the displacements.
Rigid3d MomentumMotion(const int32_t* ids, size_t n, const Vec3d* x0, const double* inv_mass,
                       const Vec3d* x1) {
  double mass = 0;
  Vec3d centre(0, 0, 0), momentum(0, 0, 0);
  for (size_t k = 0; k < n; ++k) {
    const double m = 1 / inv_mass[ids[k]];
    mass += m;
    centre += x0[ids[k]] * m;
    momentum += (x1[ids[k]] - x0[ids[k]]) * m;
  }
  centre = centre / mass;
  const Vec3d move = momentum / mass;  // of the centre, over the substep
  Vec3d spin(0, 0, 0);
  double inertia[3][3] = {};
  for (size_t k = 0; k < n; ++k) {
    const int32_t i = ids[k];
    const double m = 1 / inv_mass[i];
    const Vec3d r = x0[i] - centre;
    spin += Cross(r, (x1[i] - x0[i]) - move) * m;
    const double rr = Dot(r, r);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) inertia[a][b] -= m * r[a] * r[b];
      inertia[a][a] += m * rr;
    }
  }
  // The turn over the substep, inertia^-1 spin; a degenerate zone (a single edge) is regularised.
  const double trace = inertia[0][0] + inertia[1][1] + inertia[2][2];
  for (int a = 0; a < 3; ++a) inertia[a][a] += 1e-9 * trace + 1e-30;
  const Vec3d turn = Solve3(inertia, spin);
  const double angle = Norm(turn);
  Rigid3d t;
  if (angle > 1e-12) t.rotation = Quatd::FromAxisAngle(turn / angle, angle);
  t.translation = centre + move - t.rotation.Rotate(centre);
  return t;
}

}  // namespace

double ContinuousCollision::VertexTriangleTime(const std::array<Vec3d, 4>& x0,
                                               const std::array<Vec3d, 4>& x1) {
  return VertexTriangleHit(x0, x1).t;
}

double ContinuousCollision::EdgeEdgeTime(const std::array<Vec3d, 4>& x0,
                                         const std::array<Vec3d, 4>& x1) {
  return EdgeEdgeHit(x0, x1).t;
}

namespace {

// A face's panel side for the hierarchy: front or back if its vertices are of that side or seams,
// else 2 (seams, mixed or unlabelled).
std::vector<uint8_t> FaceSides(const std::vector<std::array<int32_t, 3>>& faces,
                               const std::vector<uint8_t>& vertex_side) {
  std::vector<uint8_t> side(faces.size(), 2);
  if (vertex_side.empty()) return side;
  for (size_t f = 0; f < faces.size(); ++f) {
    bool front = false, back = false;
    for (int32_t i : faces[f]) {
      front |= vertex_side[i] == SelfCollision::kSideFront;
      back |= vertex_side[i] == SelfCollision::kSideBack;
    }
    side[f] = front && !back ? 0 : back && !front ? 1 : 2;
  }
  return side;
}

}  // namespace

ContinuousCollision::ContinuousCollision(const std::vector<Vec3d>& rest,
                                         const std::vector<std::array<int32_t, 3>>& faces,
                                         const std::vector<std::array<int32_t, 2>>& edges,
                                         const std::vector<uint8_t>& vertex_side)
    : faces_(faces), edges_(edges), bvh_(rest, faces, FaceSides(faces, vertex_side)) {
  // Representative triangles (Curtis, Tamstorf & Manocha 2008): each vertex and each edge is
  // tested once, on behalf of the lowest-numbered triangle that holds it.
  const size_t num_vertices = rest.size();
  std::vector<int32_t> vertex_owner(num_vertices, -1);
  for (size_t f = faces.size(); f-- > 0;) {
    for (int32_t i : faces[f]) vertex_owner[i] = static_cast<int32_t>(f);
  }
  std::vector<std::pair<std::array<int32_t, 2>, int32_t>> edge_faces;
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = faces[f][k], b = faces[f][(k + 1) % 3];
      edge_faces.push_back({{std::min(a, b), std::max(a, b)}, static_cast<int32_t>(f)});
    }
  }
  std::sort(edge_faces.begin(), edge_faces.end());
  std::vector<int32_t> edge_owner(edges.size(), -1);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto it = std::lower_bound(edge_faces.begin(), edge_faces.end(),
                                     std::make_pair(edges[e], int32_t{-1}));
    if (it != edge_faces.end() && it->first == edges[e]) edge_owner[e] = it->second;
  }
  owned_.assign(faces.size(), Owned{});
  for (size_t i = 0; i < vertex_owner.size(); ++i) {
    if (vertex_owner[i] < 0) continue;
    Owned& o = owned_[vertex_owner[i]];
    o.vertex[o.num_vertices++] = static_cast<int32_t>(i);
  }
  for (size_t e = 0; e < edges.size(); ++e) {
    if (edge_owner[e] < 0) continue;
    Owned& o = owned_[edge_owner[e]];
    o.edge[o.num_edges] = static_cast<int32_t>(e);
    o.edge_ends[o.num_edges++] = edges[e];
  }
  vertex_box_.resize(num_vertices);
  face_box_.resize(faces.size());
  edge_box_.resize(edges.size());
  vertex_active_.assign(num_vertices, 1);
  face_active_.assign(faces.size(), 1);
  edge_active_.assign(edges.size(), 1);
  x_swept_.resize(num_vertices);
  vt_.reserve(4 * num_vertices);
  ee_.reserve(8 * num_vertices);
  contacts_.reserve(1024);
  zone_parent_.assign(num_vertices, -1);
  zone_members_.reserve(num_vertices);
}

void ContinuousCollision::ComputeBoxes(const Vec3d* x0, const Vec3d* x1) {
  for (size_t i = 0; i < vertex_box_.size(); ++i) {
    vertex_box_[i] = SweptBox(std::array<int32_t, 1>{static_cast<int32_t>(i)}, x0, x1);
  }
  for (size_t f = 0; f < faces_.size(); ++f) {
    face_box_[f] = SweptBox(faces_[f], x0, x1);
    const auto& t = faces_[f];
    face_active_[f] = vertex_active_[t[0]] | vertex_active_[t[1]] | vertex_active_[t[2]];
  }
  for (size_t e = 0; e < edges_.size(); ++e) {
    edge_box_[e] = SweptBox(edges_[e], x0, x1);
    edge_active_[e] = vertex_active_[edges_[e][0]] | vertex_active_[edges_[e][1]];
  }
}

void ContinuousCollision::ListCandidates(const Vec3d* x0, const Vec3d* x1, bool first,
                                         ContinuousCollisionStats* stats) {
  ComputeBoxes(x0, x1);
  vt_.clear();
  ee_.clear();
  // Triangle pairs with an active triangle that no safe patch holds, then their features: the
  // vertices and edges that each triangle represents.
  bvh_.Refit(x0, x1, face_box_.data(), face_active_.data(), first);
  const int64_t safe = bvh_.ForEachPair([&](int32_t a, int32_t b) {
    AddFeaturePairs(a, b);
    AddFeaturePairs(b, a);
  });
  if (first) stats->safe_patches = safe;
}

void ContinuousCollision::AddFeaturePairs(int32_t a, int32_t b) {
  // a's vertices against triangle b; a's edges against b's edges with the higher index (so that
  // AddFeaturePairs(b, a) adds the rest). Only pairs that share no vertex, have an active one, and
  // whose own boxes overlap.
  const Owned& oa = owned_[a];
  const Owned& ob = owned_[b];
  const auto& tri = faces_[b];
  const FBox& tri_box = face_box_[b];
  const bool b_active = face_active_[b] != 0;
  for (int k = 0; k < oa.num_vertices; ++k) {
    const int32_t p = oa.vertex[k];
    if (p == tri[0] || p == tri[1] || p == tri[2]) continue;
    if (!b_active && !vertex_active_[p]) continue;
    if (!BoxesOverlap(vertex_box_[p], tri_box)) continue;
    vt_.push_back({p, b});
  }
  for (int k = 0; k < oa.num_edges; ++k) {
    const int32_t e = oa.edge[k];
    const auto& ea = oa.edge_ends[k];
    for (int m = 0; m < ob.num_edges; ++m) {
      const int32_t g = ob.edge[m];
      const auto& eb = ob.edge_ends[m];
      if (g < e || ea[0] == eb[0] || ea[0] == eb[1] || ea[1] == eb[0] || ea[1] == eb[1]) continue;
      if (!edge_active_[e] && !edge_active_[g]) continue;
      if (!BoxesOverlap(edge_box_[e], edge_box_[g])) continue;
      ee_.push_back({e, g});
    }
  }
}

void ContinuousCollision::TestPair(const std::array<int32_t, 4>& ids, bool edge_edge,
                                   const Vec3d* x0, const Vec3d* x1) {
  std::array<Vec3d, 4> a, b;
  for (int k = 0; k < 4; ++k) {
    a[k] = x0[ids[k]];
    b[k] = x1[ids[k]];
  }
  const PairHit hit = edge_edge ? EdgeEdgeHit(a, b) : VertexTriangleHit(a, b);
  if (hit.t >= 0) contacts_.push_back({ids, hit.weight, OrientedNormal(hit, a, b)});
}

size_t ContinuousCollision::MarkActive(const Vec3d* x0, const Vec3d* x1, bool first) {
  size_t count = 0;
  for (size_t i = 0; i < vertex_active_.size(); ++i) {
    const Vec3d& ref = first ? x0[i] : x_swept_[i];
    const bool active = first ? std::abs(x1[i].x - ref.x) > kStill ||
                                    std::abs(x1[i].y - ref.y) > kStill ||
                                    std::abs(x1[i].z - ref.z) > kStill
                              : !(x1[i] == ref);
    vertex_active_[i] = active;
    count += active;
    x_swept_[i] = x1[i];
  }
  return count;
}

size_t ContinuousCollision::Detect(const Vec3d* x0, const Vec3d* x1) {
  // A contact none of whose vertices moved since the last sweep still holds (the response could
  // not move it: all kinematic); the rest are found again.
  size_t kept = 0;
  for (const Contact& c : contacts_) {
    bool moved = false;
    for (int32_t i : c.vertex) moved |= vertex_active_[i] != 0;
    if (!moved) contacts_[kept++] = c;
  }
  contacts_.resize(kept);
  for (const auto& [p, f] : vt_)
    TestPair({p, faces_[f][0], faces_[f][1], faces_[f][2]}, false, x0, x1);
  for (const auto& [e, g] : ee_) {
    TestPair({edges_[e][0], edges_[e][1], edges_[g][0], edges_[g][1]}, true, x0, x1);
  }
  return contacts_.size();
}

void ContinuousCollision::ApplyCorrections(const Params& params, const double* inv_mass, Vec3d* x1,
                                           Vec3d* v) const {
  for (const Contact& c : contacts_) {
    double gap = 0, denom = 0, approach = 0;
    for (int k = 0; k < 4; ++k) {
      gap += c.weight[k] * Dot(c.normal, x1[c.vertex[k]]);
      approach += c.weight[k] * Dot(c.normal, v[c.vertex[k]]);
      denom += c.weight[k] * c.weight[k] * inv_mass[c.vertex[k]];
    }
    if (denom <= 0) continue;  // all kinematic: left to the impact zones
    if (gap < params.separation_m) {
      const double lambda = (params.separation_m - gap) / denom;
      for (int k = 0; k < 4; ++k) {
        x1[c.vertex[k]] += c.normal * (c.weight[k] * inv_mass[c.vertex[k]] * lambda);
      }
    }
    if (approach < 0) {
      const double mu = -approach / denom;
      for (int k = 0; k < 4; ++k) {
        v[c.vertex[k]] += c.normal * (c.weight[k] * inv_mass[c.vertex[k]] * mu);
      }
    }
  }
}

int32_t ContinuousCollision::Find(int32_t i) {
  while (zone_parent_[i] != i) {
    zone_parent_[i] = zone_parent_[zone_parent_[i]];
    i = zone_parent_[i];
  }
  return i;
}

void ContinuousCollision::MergeZones() {
  for (const Contact& c : contacts_) {
    for (int32_t i : c.vertex) {
      if (zone_parent_[i] < 0) {
        zone_parent_[i] = i;
        zone_members_.push_back(i);
      }
    }
    const int32_t root = Find(c.vertex[0]);
    for (int k = 1; k < 4; ++k) {
      const int32_t other = Find(c.vertex[k]);
      if (other != root) zone_parent_[std::max(root, other)] = std::min(root, other);
    }
  }
}

void ContinuousCollision::MoveZonesRigidly(const Vec3d* x0, const double* inv_mass, double dt_s,
                                           Vec3d* x1, Vec3d* v) {
  // Members grouped by zone (root), in vertex order within a zone.
  for (int32_t i : zone_members_) zone_parent_[i] = Find(i);
  std::vector<int32_t>& members = zone_members_;
  std::sort(members.begin(), members.end(), [&](int32_t a, int32_t b) {
    const int32_t ra = zone_parent_[a], rb = zone_parent_[b];
    return ra != rb ? ra < rb : a < b;
  });
  for (size_t begin = 0; begin < members.size();) {
    size_t end = begin;
    while (end < members.size() && zone_parent_[members[end]] == zone_parent_[members[begin]]) {
      ++end;
    }
    int leader = -1;
    const Rigid3d motion = ZoneMotion(&members[begin], end - begin, x0, inv_mass, x1, &leader);
    for (size_t k = begin; k < end; ++k) {
      const int32_t i = members[k];
      if (inv_mass[i] <= 0 && PinchOf(i) == leader) continue;  // grasped: as driven
      const Vec3d target = motion * x0[i];
      if (!std::isfinite(target.x + target.y + target.z)) continue;
      x1[i] = target;
      v[i] = (target - x0[i]) / dt_s;
    }
    begin = end;
  }
}

Rigid3d ContinuousCollision::ZoneMotion(const int32_t* ids, size_t n, const Vec3d* x0,
                                        const double* inv_mass, const Vec3d* x1, int* leader) {
  // A zone that holds grasped nodes follows them: the rigid motion that best maps their start
  // positions onto their driven end positions. If it holds nodes of both pinches, it follows the
  // one it holds more nodes of, and the other pinch's nodes move with it (they are driven back to
  // their hand in the next substep). Otherwise the zone keeps its linear and angular momentum
  // over the substep.
  int count[2] = {0, 0};
  for (size_t k = 0; k < n; ++k) {
    if (inv_mass[ids[k]] <= 0) ++count[PinchOf(ids[k])];
  }
  *leader = count[0] + count[1] == 0 ? -1 : count[1] > count[0] ? 1 : 0;
  zone_from_.clear();
  zone_to_.clear();
  for (size_t k = 0; k < n; ++k) {
    if (inv_mass[ids[k]] > 0 || PinchOf(ids[k]) != *leader) continue;
    zone_from_.push_back(x0[ids[k]]);
    zone_to_.push_back(x1[ids[k]]);
  }
  if (!zone_from_.empty()) return BestRigidMotion(zone_from_, zone_to_);
  return MomentumMotion(ids, n, x0, inv_mass, x1);
}

ContinuousCollisionStats ContinuousCollision::Resolve(const Params& params, const Vec3d* x0,
                                                      const double* inv_mass, const int8_t* pinch,
                                                      double dt_s, Vec3d* x1, Vec3d* v) {
  ContinuousCollisionStats stats;
  pinch_ = pinch;
  contacts_.clear();
  size_t found = CorrectionSweeps(params, x0, inv_mass, x1, v, &stats);
  for (int it = 0; found > 0 && it < params.zone_iterations; ++it) {
    MergeZones();
    MoveZonesRigidly(x0, inv_mass, dt_s, x1, v);
    found = Sweep(x0, x1, &stats);
  }
  stats.zone_vertices = static_cast<int64_t>(zone_members_.size());
  // The last resort: zones that hold nodes of two pinches cannot move rigidly, so what still
  // collides stays where it started, grasped nodes too (they catch up with the hand in the next
  // substep). The start is free of intersections, so this ends when nothing collides.
  for (int it = 0; found > 0 && it < params.freeze_iterations; ++it) {
    MergeZones();
    for (int32_t i : zone_members_) {
      x1[i] = x0[i];
      v[i] = Vec3d(0, 0, 0);
    }
    stats.frozen_vertices = static_cast<int64_t>(zone_members_.size());
    found = Sweep(x0, x1, &stats);
  }
  stats.unresolved = static_cast<int64_t>(found);
  if (params.check_culling) stats.culling_misses = CountCullingMisses(x0, x1, found);
  for (int32_t i : zone_members_) {
    if (Find(i) == i) ++stats.zones;
  }
  for (int32_t i : zone_members_) zone_parent_[i] = -1;
  zone_members_.clear();
  return stats;
}

size_t ContinuousCollision::CorrectionSweeps(const Params& params, const Vec3d* x0,
                                             const double* inv_mass, Vec3d* x1, Vec3d* v,
                                             ContinuousCollisionStats* stats) {
  if (MarkActive(x0, x1, true) == 0) return 0;
  ListCandidates(x0, x1, true, stats);
  size_t found = Detect(x0, x1);
  ++stats->sweeps;
  stats->candidates = static_cast<int64_t>(vt_.size() + ee_.size());
  stats->collisions = static_cast<int64_t>(found);
  for (int it = 0; found > 0 && it < params.impulse_iterations; ++it) {
    ApplyCorrections(params, inv_mass, x1, v);
    found = Sweep(x0, x1, stats);
  }
  return found;
}

int64_t ContinuousCollision::CountCullingMisses(const Vec3d* x0, const Vec3d* x1, size_t found) {
  ContinuousCollisionStats unused;
  contacts_.clear();
  bvh_.SetCulling(false);
  MarkActive(x0, x1, true);
  ListCandidates(x0, x1, true, &unused);
  const size_t all = Detect(x0, x1);
  bvh_.SetCulling(true);
  contacts_.clear();
  return static_cast<int64_t>(all > found ? all - found : 0);
}

size_t ContinuousCollision::Sweep(const Vec3d* x0, const Vec3d* x1,
                                  ContinuousCollisionStats* stats) {
  ++stats->sweeps;
  if (MarkActive(x0, x1, false) == 0) return contacts_.size();
  ListCandidates(x0, x1, false, stats);
  return Detect(x0, x1);
}

}  // namespace vrg
