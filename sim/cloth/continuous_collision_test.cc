#include "sim/cloth/continuous_collision.h"

#include <gtest/gtest.h>

#include <random>

#include "sim/cloth/self_collision.h"
#include "sim/model/self_intersection.h"

namespace vrg {
namespace {

using Faces = std::vector<std::array<int32_t, 3>>;
using Edges = std::vector<std::array<int32_t, 2>>;

// Two n x n sheets of spacing h: the lower at z = 0, the upper at z = gap, offset in x and y so
// that no vertex sits exactly above another.
struct TwoSheets {
  std::vector<Vec3d> x;
  Faces faces;
  Edges edges;
  std::vector<uint8_t> side;
  double h;
};

TwoSheets MakeTwoSheets(int n, double h, double gap) {
  TwoSheets s;
  s.h = h;
  for (int sheet = 0; sheet < 2; ++sheet) {
    const int32_t base = static_cast<int32_t>(s.x.size());
    const double off = sheet * 0.37 * h;
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        s.x.push_back({i * h + off, j * h + 0.61 * off, sheet * gap});
        s.side.push_back(SelfCollision::kSideUnknown);
      }
    }
    auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  }
  for (const auto& f : s.faces) {
    for (int k = 0; k < 3; ++k) {
      s.edges.push_back({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
    }
  }
  std::sort(s.edges.begin(), s.edges.end());
  s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
  return s;
}

TEST(ContinuousCollisionTest, AVertexThroughATriangleIsFoundAtTheCrossingTime) {
  // p falls from z = 1 to z = -1 through the triangle in z = 0: coplanar at t = 0.5.
  const std::array<Vec3d, 4> x0 = {Vec3d(0.2, 0.2, 1), Vec3d(0, 0, 0), Vec3d(1, 0, 0),
                                   Vec3d(0, 1, 0)};
  std::array<Vec3d, 4> x1 = x0;
  x1[0].z = -1;
  EXPECT_NEAR(ContinuousCollision::VertexTriangleTime(x0, x1), 0.5, 1e-9);
  // Passing beside the triangle, or stopping short of it, is no contact.
  x1[0] = {0.8, 0.8, -1};
  std::array<Vec3d, 4> beside = x0;
  beside[0] = {0.8, 0.8, 1};
  EXPECT_EQ(ContinuousCollision::VertexTriangleTime(beside, x1), -1);
  x1 = x0;
  x1[0].z = 0.01;
  EXPECT_EQ(ContinuousCollision::VertexTriangleTime(x0, x1), -1);
  // A triangle that turns onto a resting point: the cubic's root, not an end point.
  std::array<Vec3d, 4> t0 = {Vec3d(0.2, 0.2, 0.1), Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(0, 1, 1)};
  std::array<Vec3d, 4> t1 = t0;
  t1[3] = {0, 1, -1};
  const double t = ContinuousCollision::VertexTriangleTime(t0, t1);
  ASSERT_GT(t, 0);
  // At t the triangle's plane passes through p: c's height is 1 - 2t, the plane's at p is
  // (1 - 2t) * 0.2 (p's barycentric on c), equal to 0.1.
  EXPECT_NEAR((1 - 2 * t) * 0.2, 0.1, 1e-9);
}

TEST(ContinuousCollisionTest, CrossingEdgesAreFoundParallelOnesThatMissAreNot) {
  // Edge (p, q) along x at z = 1 moves down through edge (r, s) along y at z = 0.
  const std::array<Vec3d, 4> x0 = {Vec3d(-1, 0.3, 1), Vec3d(1, 0.3, 1), Vec3d(0.1, -1, 0),
                                   Vec3d(0.1, 1, 0)};
  std::array<Vec3d, 4> x1 = x0;
  x1[0].z = x1[1].z = -3;
  EXPECT_NEAR(ContinuousCollision::EdgeEdgeTime(x0, x1), 0.25, 1e-9);
  // Shifted so that the crossing point is past r-s's end: no contact.
  std::array<Vec3d, 4> y0 = x0, y1 = x1;
  y0[0].y = y0[1].y = y1[0].y = y1[1].y = 1.5;
  EXPECT_EQ(ContinuousCollision::EdgeEdgeTime(y0, y1), -1);
  // Parallel edges in parallel planes that stay apart: coplanar throughout, never in contact.
  const std::array<Vec3d, 4> p0 = {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 1, 0)};
  std::array<Vec3d, 4> p1 = p0;
  p1[2].y = p1[3].y = 0.5;
  EXPECT_EQ(ContinuousCollision::EdgeEdgeTime(p0, p1), -1);
}

TEST(ContinuousCollisionTest, ASheetDrivenThroughAnotherEndsAboveItWithNoIntersection) {
  TwoSheets s = MakeTwoSheets(8, 0.02, 0.01);
  const size_t half = s.x.size() / 2;
  std::vector<Vec3d> x0 = s.x, x1 = s.x, v(s.x.size(), Vec3d(0, 0, 0));
  std::vector<double> inv_mass(s.x.size(), 1.0);
  // The upper sheet tilts in one substep: its far side falls 3 cm, 2 cm through the lower one.
  const double dt = 1.0 / 240;
  for (size_t i = half; i < s.x.size(); ++i) {
    const double drop = 0.03 * x0[i].x / (8 * s.h);
    x1[i].z -= drop;
    v[i] = {0, 0, -drop / dt};
  }
  SelfIntersectionCounter counter(s.faces);
  ASSERT_GT(counter.Count(x1).intersecting_edges, 0) << "uncorrected, it passes through";
  ContinuousCollision ccd(s.x, s.faces, s.edges, s.side);
  const ContinuousCollisionStats st =
      ccd.Resolve({}, x0.data(), inv_mass.data(), nullptr, dt, x1.data(), v.data());
  EXPECT_GT(st.collisions, 0);
  EXPECT_EQ(st.unresolved, 0);
  EXPECT_EQ(counter.Count(x1).intersecting_edges, 0);
  // The layers stay in order: every upper vertex is above the lower sheet's surface where it
  // projects onto it along z.
  int over = 0;
  for (size_t i = half; i < s.x.size(); ++i) {
    for (size_t f = 0; f < s.faces.size() / 2; ++f) {
      const Vec3d &a = x1[s.faces[f][0]], &b = x1[s.faces[f][1]], &c = x1[s.faces[f][2]];
      const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      const double u = ((x1[i].x - a.x) * (c.y - a.y) - (c.x - a.x) * (x1[i].y - a.y)) / det;
      const double w = ((b.x - a.x) * (x1[i].y - a.y) - (x1[i].x - a.x) * (b.y - a.y)) / det;
      if (u < 0 || w < 0 || u + w > 1) continue;
      EXPECT_GT(x1[i].z, a.z + u * (b.z - a.z) + w * (c.z - a.z)) << i;
      ++over;
      break;
    }
  }
  EXPECT_GT(over, 40);
}

TEST(ContinuousCollisionTest, AKinematicSheetPushesTheFreeOneAheadOfIt) {
  TwoSheets s = MakeTwoSheets(6, 0.02, 0.01);
  const size_t half = s.x.size() / 2;
  std::vector<Vec3d> x0 = s.x, x1 = s.x, v(s.x.size(), Vec3d(0, 0, 0));
  std::vector<double> inv_mass(s.x.size(), 1.0);
  for (size_t i = half; i < s.x.size(); ++i) {
    inv_mass[i] = 0;  // held: it must move as driven
    x1[i].z -= 0.03;
  }
  ContinuousCollision ccd(s.x, s.faces, s.edges, s.side);
  const std::vector<Vec3d> driven = x1;
  const ContinuousCollisionStats st =
      ccd.Resolve({}, x0.data(), inv_mass.data(), nullptr, 1.0 / 240, x1.data(), v.data());
  EXPECT_EQ(st.unresolved, 0);
  for (size_t i = half; i < s.x.size(); ++i) EXPECT_EQ(x1[i], driven[i]) << "held nodes stay";
  SelfIntersectionCounter counter(s.faces);
  EXPECT_EQ(counter.Count(x1).intersecting_edges, 0);
  // Under the held sheet (not at the lower sheet's rim, which it does not cover), the free sheet
  // was pushed ahead of it.
  for (size_t i = 0; i < half; ++i) {
    if (x0[i].x > 0.01 && x0[i].y > 0.01) {
      EXPECT_LT(x1[i].z, -0.02 + 1e-9) << i;
    }
  }
}

TEST(ContinuousCollisionTest, RandomMotionsOfACrumpledPairStayIntersectionFree) {
  // Start free of intersections, then many substeps of random motion large against the gap:
  // every end state is free of intersections, whatever the corrections and zones did.
  TwoSheets s = MakeTwoSheets(6, 0.02, 0.006);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.004);
  std::vector<Vec3d> x = s.x, v(s.x.size(), Vec3d(0, 0, 0));
  std::vector<double> inv_mass(s.x.size(), 1.0);
  ContinuousCollision ccd(s.x, s.faces, s.edges, s.side);
  SelfIntersectionCounter counter(s.faces);
  int64_t collisions = 0;
  for (int step = 0; step < 60; ++step) {
    std::vector<Vec3d> x1 = x;
    for (Vec3d& p : x1) p += Vec3d(noise(rng), noise(rng), noise(rng));
    ContinuousCollision::Params params;
    params.check_culling = true;
    const ContinuousCollisionStats st =
        ccd.Resolve(params, x.data(), inv_mass.data(), nullptr, 1.0 / 240, x1.data(), v.data());
    collisions += st.collisions;
    ASSERT_EQ(st.unresolved, 0) << "step " << step;
    ASSERT_EQ(st.culling_misses, 0) << "step " << step;
    ASSERT_EQ(counter.Count(x1).intersecting_edges, 0) << "step " << step;
    x = x1;
  }
  EXPECT_GT(collisions, 20) << "the motions did collide";
}

TEST(ContinuousCollisionTest, SameInputsGiveBitIdenticalResults) {
  TwoSheets s = MakeTwoSheets(6, 0.02, 0.006);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.006);
  std::vector<Vec3d> x1 = s.x;
  for (Vec3d& p : x1) p += Vec3d(noise(rng), noise(rng), noise(rng));
  std::vector<double> inv_mass(s.x.size(), 1.0);
  auto run = [&] {
    ContinuousCollision ccd(s.x, s.faces, s.edges, s.side);
    std::vector<Vec3d> y = x1, v(s.x.size(), Vec3d(0, 0, 0));
    ccd.Resolve({}, s.x.data(), inv_mass.data(), nullptr, 1.0 / 240, y.data(), v.data());
    return y;
  };
  const std::vector<Vec3d> a = run(), b = run();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
}

TEST(ContinuousCollisionTest, TheBestRigidMotionRecoversATurnAndAShift) {
  const std::vector<Vec3d> from = {Vec3d(0, 0, 0), Vec3d(0.1, 0, 0), Vec3d(0, 0.05, 0.02),
                                   Vec3d(0.03, 0.01, -0.04)};
  Rigid3d truth;
  truth.rotation = Quatd::FromAxisAngle({0.3, -1, 0.5}, 0.7);
  truth.translation = {0.2, -0.1, 0.05};
  std::vector<Vec3d> to;
  for (const Vec3d& p : from) to.push_back(truth * p);
  const Rigid3d fit = BestRigidMotion(from, to);
  for (const Vec3d& p : from) {
    const Vec3d d = fit * p - truth * p;
    EXPECT_LT(Norm(d), 1e-9);
  }
}

}  // namespace
}  // namespace vrg
