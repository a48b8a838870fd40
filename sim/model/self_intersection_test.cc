#include "sim/model/self_intersection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vrg {
namespace {

using Faces = std::vector<std::array<int32_t, 3>>;

// An n x n grid of quads (two triangles each) in the plane z = `z`, spacing `h`, shifted by `dx`
// along x and y.
void AddGrid(int n, double h, double z, std::vector<Vec3d>* x, Faces* faces, double dx = 0) {
  const int32_t base = static_cast<int32_t>(x->size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) x->push_back({i * h + dx, j * h + 0.7 * dx, z});
  auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      faces->push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      faces->push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

// Independent reference in floating point (Moller-Trumbore on each edge as a segment): valid for
// generic positions, where no edge passes within rounding of a triangle's boundary.
bool SegmentHitsTriangle(const Vec3d& p, const Vec3d& q, const Vec3d& a, const Vec3d& b,
                         const Vec3d& c) {
  const Vec3d d = q - p, e1 = b - a, e2 = c - a;
  const Vec3d h = Cross(d, e2);
  const double det = Dot(e1, h);
  if (std::abs(det) < 1e-15) return false;
  const Vec3d s = p - a;
  const double u = Dot(s, h) / det;
  const Vec3d qv = Cross(s, e1);
  const double v = Dot(d, qv) / det;
  const double t = Dot(e2, qv) / det;
  return u > 0 && v > 0 && u + v < 1 && t > 0 && t < 1;
}

int64_t FloatingPointCount(const Faces& faces, const std::vector<Vec3d>& x,
                           const std::vector<std::array<int32_t, 2>>& edges) {
  int64_t n = 0;
  for (const auto& e : edges) {
    bool hit = false;
    for (const auto& t : faces) {
      if (e[0] == t[0] || e[0] == t[1] || e[0] == t[2] || e[1] == t[0] || e[1] == t[1] ||
          e[1] == t[2])
        continue;
      hit |= SegmentHitsTriangle(x[e[0]], x[e[1]], x[t[0]], x[t[1]], x[t[2]]);
    }
    n += hit;
  }
  return n;
}

TEST(SelfIntersection, AnEdgeThroughATriangleIsCountedTouchingIsNot) {
  // T2 stands in the plane x = y and passes through T1 (z = 0): its edge at (0.2, 0.2) pierces T1,
  // and T1's hypotenuse pierces T2. T1's other edges meet T2's plane only at the vertex (0, 0, 0),
  // which touches it: not counted.
  const std::vector<Vec3d> x = {{0, 0, 0},       {1, 0, 0},      {0, 1, 0},
                                {0.2, 0.2, -0.5}, {0.2, 0.2, 0.5}, {2, 2, 0}};
  const Faces faces = {{0, 1, 2}, {3, 4, 5}};
  const SelfIntersection r = CountSelfIntersections(faces, x);
  EXPECT_EQ(r.intersecting_edges, 2);
  EXPECT_EQ(r.pairs, 2);
  // Lifted so that T2's lower end rests exactly on T1 (touching): nothing pierces.
  std::vector<Vec3d> touching = x;
  touching[3].z = 0;
  touching[4].z = 1;
  touching[5].z = 0.5;
  EXPECT_EQ(CountSelfIntersections(faces, touching).intersecting_edges, 0);
}

TEST(SelfIntersection, LayersApartDoNotIntersectLayersCrossingDo) {
  std::vector<Vec3d> x;
  Faces faces;
  AddGrid(10, 0.02, 0, &x, &faces);
  // A second layer 6 mm above, shifted so that no edge of one lies over an edge of the other.
  AddGrid(10, 0.02, 0.006, &x, &faces, 0.0063);
  SelfIntersectionCounter counter(faces);
  EXPECT_EQ(counter.Count(x).intersecting_edges, 0);
  // Push a 3 x 3 patch of the upper layer 1 cm down through the lower one. Where two sheets cross,
  // edges of each pierce the other: the upper layer's edges from the patch to the rest of it, and
  // the lower layer's edges under the dent's slopes. None far from the dent.
  const int32_t upper = 121;
  for (int j = 4; j <= 6; ++j)
    for (int i = 4; i <= 6; ++i) x[upper + j * 11 + i].z = -0.004;
  const SelfIntersection r = counter.Count(x);
  EXPECT_EQ(r.intersecting_edges, counter.CountBruteForce(x).intersecting_edges);
  int64_t from_upper = 0, from_lower = 0;
  for (size_t e = 0; e < counter.edges().size(); ++e) {
    if (!counter.piercing()[e]) continue;
    const auto& ed = counter.edges()[e];
    const Vec3d mid = (x[ed[0]] + x[ed[1]]) * 0.5;
    EXPECT_GT(mid.x, 0.06) << "edge " << ed[0] << "-" << ed[1];
    EXPECT_LT(mid.x, 0.15) << "edge " << ed[0] << "-" << ed[1];
    if (ed[0] >= upper) {
      ++from_upper;
      EXPECT_NE(x[ed[0]].z > 0, x[ed[1]].z > 0) << "an upper edge crosses z = 0 to pierce";
    } else {
      ++from_lower;
    }
  }
  EXPECT_GT(from_upper, 0);
  EXPECT_GT(from_lower, 0);
}

// Crumpled meshes: the grid agrees with testing every pair, and both with an independent
// floating-point test, on every seed.
TEST(SelfIntersection, MatchesBruteForceAndFloatingPointOnRandomMeshes) {
  for (uint32_t seed = 0; seed < 12; ++seed) {
    std::vector<Vec3d> x;
    Faces faces;
    AddGrid(12, 0.02, 0, &x, &faces);
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, seed < 6 ? 0.01 : 0.04);
    for (Vec3d& p : x) p += Vec3d(noise(rng), noise(rng), noise(rng));
    SelfIntersectionCounter counter(faces);
    const SelfIntersection fast = counter.Count(x);
    const SelfIntersection brute = counter.CountBruteForce(x);
    EXPECT_EQ(fast.intersecting_edges, brute.intersecting_edges) << "seed " << seed;
    EXPECT_EQ(fast.pairs, brute.pairs) << "seed " << seed;
    EXPECT_EQ(fast.intersecting_edges, FloatingPointCount(faces, x, counter.edges()))
        << "seed " << seed;
    if (seed >= 6) {
      EXPECT_GT(fast.intersecting_edges, 0) << "a badly crumpled sheet crosses itself";
    }
  }
}

TEST(SelfIntersection, SameCountForFloatAndDoubleAndAfterAGridTranslation) {
  std::vector<Vec3d> x;
  Faces faces;
  AddGrid(12, 0.02, 0, &x, &faces);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.03);
  for (Vec3d& p : x) p = ToDouble(ToFloat(p + Vec3d(noise(rng), noise(rng), noise(rng))));
  std::vector<Vec3f> xf;
  for (const Vec3d& p : x) xf.push_back(ToFloat(p));
  SelfIntersectionCounter counter(faces);
  const int64_t n = counter.Count(x).intersecting_edges;
  EXPECT_GT(n, 0);
  EXPECT_EQ(counter.Count(xf).intersecting_edges, n);
  std::vector<Vec3d> moved = x;
  for (Vec3d& p : moved) p += Vec3d(0.5, -0.25, 1.0);  // multiples of the 2^-24 m grid
  EXPECT_EQ(counter.Count(moved).intersecting_edges, n);
}

TEST(SelfIntersection, NonFiniteVerticesAreLeftOutAndCounted) {
  std::vector<Vec3d> x;
  Faces faces;
  AddGrid(4, 0.02, 0, &x, &faces);
  x[7] = Vec3d(NAN, 0, 0);
  x[8] = Vec3d(1e6, 0, 0);  // beyond +-64 m
  const SelfIntersection r = CountSelfIntersections(faces, x);
  EXPECT_EQ(r.skipped_vertices, 2);
  EXPECT_EQ(r.intersecting_edges, 0);
}

}  // namespace
}  // namespace vrg
