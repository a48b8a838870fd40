#include "sim/cloth/normal_cone_bvh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "sim/cloth/continuous_collision.h"

namespace vrg {
namespace {

using Faces = std::vector<std::array<int32_t, 3>>;
using FBox = NormalConeBvh::FBox;

// An n x n sheet of spacing h in the plane z = 0, two triangles a square.
struct Sheet {
  std::vector<Vec3d> x;
  Faces faces;
};

Sheet MakeSheet(int n, double h) {
  Sheet s;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) s.x.push_back({i * h, j * h, 0});
  }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return s;
}

std::vector<FBox> SweptBoxes(const Faces& faces, const std::vector<Vec3d>& x0,
                             const std::vector<Vec3d>& x1) {
  std::vector<FBox> boxes;
  for (const auto& f : faces) {
    FBox b = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
    for (int32_t i : f) {
      for (const Vec3d* p : {&x0[i], &x1[i]}) {
        for (int k = 0; k < 3; ++k) {
          b[k] = std::min(b[k], static_cast<float>((*p)[k] - 2e-5));
          b[k + 3] = std::max(b[k + 3], static_cast<float>((*p)[k] + 2e-5));
        }
      }
    }
    boxes.push_back(b);
  }
  return boxes;
}

std::set<std::pair<int32_t, int32_t>> Pairs(NormalConeBvh* bvh, const Faces& faces,
                                            const std::vector<Vec3d>& x0,
                                            const std::vector<Vec3d>& x1) {
  const std::vector<FBox> boxes = SweptBoxes(faces, x0, x1);
  const std::vector<uint8_t> active(faces.size(), 1);
  bvh->Refit(x0.data(), x1.data(), boxes.data(), active.data(), true);
  std::set<std::pair<int32_t, int32_t>> pairs;
  bvh->ForEachPair([&](int32_t a, int32_t b) {
    EXPECT_NE(a, b);
    const bool added = pairs.insert({std::min(a, b), std::max(a, b)}).second;
    EXPECT_TRUE(added) << "pair " << a << ", " << b << " visited twice";
  });
  return pairs;
}

// Whether any vertex-triangle or edge-edge pair of faces a and b that share no vertex meets along
// the straight paths x0 -> x1.
bool FeaturesMeet(const Faces& faces, int32_t a, int32_t b, const std::vector<Vec3d>& x0,
                  const std::vector<Vec3d>& x1) {
  const auto shares = [](int32_t v, const std::array<int32_t, 3>& f) {
    return v == f[0] || v == f[1] || v == f[2];
  };
  for (const auto& [fa, fb] : {std::pair(faces[a], faces[b]), std::pair(faces[b], faces[a])}) {
    for (int32_t p : fa) {
      if (shares(p, fb)) continue;
      const std::array<int32_t, 4> ids = {p, fb[0], fb[1], fb[2]};
      std::array<Vec3d, 4> y0, y1;
      for (int k = 0; k < 4; ++k) y0[k] = x0[ids[k]], y1[k] = x1[ids[k]];
      if (ContinuousCollision::VertexTriangleTime(y0, y1) >= 0) return true;
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::array<int32_t, 4> ids = {faces[a][i], faces[a][(i + 1) % 3], faces[b][j],
                                          faces[b][(j + 1) % 3]};
      if (ids[0] == ids[2] || ids[0] == ids[3] || ids[1] == ids[2] || ids[1] == ids[3]) continue;
      std::array<Vec3d, 4> y0, y1;
      for (int k = 0; k < 4; ++k) y0[k] = x0[ids[k]], y1[k] = x1[ids[k]];
      if (ContinuousCollision::EdgeEdgeTime(y0, y1) >= 0) return true;
    }
  }
  return false;
}

TEST(NormalConeBvhTest, AFlatSheetMovingRigidlyIsOneSafePatch) {
  const Sheet s = MakeSheet(12, 0.01);
  NormalConeBvh bvh(s.x, s.faces, {});
  std::vector<Vec3d> x1 = s.x;
  for (Vec3d& p : x1) p = Vec3d(p.x + 0.003, p.y - 0.001, p.z + 0.002 + 0.05 * p.x);  // tilts
  EXPECT_TRUE(Pairs(&bvh, s.faces, s.x, x1).empty());
  EXPECT_TRUE(bvh.RootSafe());
}

TEST(NormalConeBvhTest, TwoSeparateSheetsFacingTheSameWayAreNotCulledAgainstEachOther) {
  // Two sheets 1 mm apart, disconnected, normals both +z: every pair of overlapping faces across
  // them must be visited (nodes mixing the sheets are not connected, so never safe).
  Sheet a = MakeSheet(6, 0.01);
  const Sheet b = MakeSheet(6, 0.01);
  const int32_t base = static_cast<int32_t>(a.x.size());
  const int32_t num_a_faces = static_cast<int32_t>(a.faces.size());
  for (const Vec3d& p : b.x) a.x.push_back({p.x + 0.003, p.y + 0.004, 0.001});
  for (const auto& f : b.faces) a.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  NormalConeBvh bvh(a.x, a.faces, {});
  std::vector<Vec3d> x1 = a.x;
  for (int32_t i = base; i < static_cast<int32_t>(x1.size()); ++i) x1[i].z -= 0.002;  // through
  const auto pairs = Pairs(&bvh, a.faces, a.x, x1);
  EXPECT_FALSE(bvh.RootSafe());
  const std::vector<FBox> boxes = SweptBoxes(a.faces, a.x, x1);
  int crossing = 0;
  for (int32_t f = 0; f < num_a_faces; ++f) {
    for (int32_t g = num_a_faces; g < static_cast<int32_t>(a.faces.size()); ++g) {
      if (!BoxesOverlap(boxes[f], boxes[g])) continue;
      ++crossing;
      EXPECT_TRUE(pairs.count({f, g})) << f << ", " << g;
    }
  }
  EXPECT_GT(crossing, 100);
}

TEST(NormalConeBvhTest, EveryCulledPairOfADeformingSheetIsFreeOfContacts) {
  // Random smooth bends and a sheet folding over onto itself: whatever pair of faces is skipped,
  // brute force finds no contact between their features.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 10;
  const double h = 0.01;
  const Sheet s = MakeSheet(n, h);
  NormalConeBvh bvh(s.x, s.faces, {});
  int culled_total = 0, visited_total = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Vec3d> x0 = s.x, x1 = s.x;
    const double fold0 = trial < 6 ? 0.3 * u(rng) : M_PI - 0.4 + 0.1 * u(rng);
    const double fold1 = trial < 6 ? 0.3 * u(rng) : M_PI - 0.02;
    const double bend = 2 * u(rng);
    for (size_t i = 0; i < s.x.size(); ++i) {
      // Bend along x (a curve of angle `bend` / m), then fold the half x > mid about x = mid.
      const auto place = [&](double fold) {
        const double mid = n * h / 2;
        const Vec3d& p = s.x[i];
        Vec3d q(p.x, p.y, 0.01 * std::sin(bend * 10 * p.y));
        if (p.x > mid) {
          const double r = p.x - mid;
          q.x = mid + r * std::cos(fold);
          q.z += r * std::sin(fold);
        }
        return q;
      };
      x0[i] = place(fold0);
      x1[i] = place(fold1);
    }
    const auto pairs = Pairs(&bvh, s.faces, x0, x1);
    const std::vector<FBox> boxes = SweptBoxes(s.faces, x0, x1);
    for (int32_t f = 0; f < static_cast<int32_t>(s.faces.size()); ++f) {
      for (int32_t g = f + 1; g < static_cast<int32_t>(s.faces.size()); ++g) {
        if (!BoxesOverlap(boxes[f], boxes[g])) continue;
        if (pairs.count({f, g})) {
          ++visited_total;
          continue;
        }
        ++culled_total;
        EXPECT_FALSE(FeaturesMeet(s.faces, f, g, x0, x1)) << "trial " << trial << ": " << f << g;
      }
    }
  }
  // The culling does work: most overlapping pairs are neighbours in a smooth patch.
  EXPECT_GT(culled_total, visited_total);
  EXPECT_GT(visited_total, 0);
}

TEST(NormalConeBvhTest, PanelSidesGoToSeparateSubtrees) {
  // A sheet folded flat onto itself is two layers facing opposite ways; with the halves as two
  // groups, each half is a safe patch and only pairs across the halves are visited.
  const int n = 8;
  const double h = 0.01;
  Sheet s = MakeSheet(n, h);
  std::vector<uint8_t> group(s.faces.size());
  std::vector<Vec3d> x0 = s.x;
  for (Vec3d& p : x0) {
    if (p.x > n * h / 2) p = Vec3d(n * h - p.x, p.y, 0.002);
  }
  for (size_t f = 0; f < s.faces.size(); ++f) {
    double cx = 0;
    for (int32_t i : s.faces[f]) cx += s.x[i].x / 3;
    group[f] = cx > n * h / 2 ? 1 : 0;
  }
  NormalConeBvh bvh(s.x, s.faces, group);
  std::vector<Vec3d> x1 = x0;
  for (Vec3d& p : x1) p.z += 0.0005;
  for (const auto& [f, g] : Pairs(&bvh, s.faces, x0, x1)) {
    const bool across = group[f] != group[g];
    // The fold's own column of faces bends through 180 degrees: its neighbours are visited too.
    double cf = 0, cg = 0;
    for (int32_t i : s.faces[f]) cf += s.x[i].x / 3;
    for (int32_t i : s.faces[g]) cg += s.x[i].x / 3;
    const bool at_fold = std::abs(cf - n * h / 2) < 1.5 * h && std::abs(cg - n * h / 2) < 1.5 * h;
    EXPECT_TRUE(across || at_fold) << f << ", " << g;
  }
}

}  // namespace
}  // namespace vrg
