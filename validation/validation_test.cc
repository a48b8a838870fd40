#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"
#include "validation/mesh_tracker.h"
#include "validation/tracking_eval.h"

namespace vrg {
namespace {

std::vector<Vec3f> Lattice(int n, float spacing) {
  std::vector<Vec3f> v;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) v.push_back({spacing * i, spacing * j, spacing * k});
  return v;
}

TEST(Metrics, IdentityIsZero) {
  const std::vector<Vec3f> a = Lattice(10, 0.05f);
  EXPECT_EQ(CorrespondenceDistance(a, a), 0.0);
  EXPECT_EQ(ChamferDistance(a, a), 0.0);
  EXPECT_EQ(NocsDistance(a, a, 1.9), 0.0);
  const std::array<double, 5> acc = Accuracies({0, 0, 0});
  for (double x : acc) EXPECT_EQ(x, 1.0);
}

TEST(Metrics, KnownRigidOffset) {
  const std::vector<Vec3f> a = Lattice(10, 0.05f);
  std::vector<Vec3f> b = a;
  const Vec3f off(0.003f, 0.004f, 0.0f);  // 5 mm, far below the 5 cm spacing
  for (Vec3f& p : b) p += off;
  EXPECT_NEAR(CorrespondenceDistance(b, a), 0.005, 1e-6);
  EXPECT_NEAR(ChamferDistance(b, a), 0.005, 1e-6);  // every nearest neighbour is the shifted twin
  // D_nocs is in canonical metres: NOCS offsets scaled by the box's longest edge.
  EXPECT_NEAR(NocsDistance(b, a, 2.0), 0.010, 2e-6);
  // A_d at 3, 5, 8, 10, 15 cm for per-frame distances 2, 4, 9, 20 cm and a NaN frame (a failure).
  const std::array<double, 5> acc = Accuracies({0.02, 0.04, 0.09, 0.20, NAN});
  EXPECT_DOUBLE_EQ(acc[0], 1.0 / 5);
  EXPECT_DOUBLE_EQ(acc[1], 2.0 / 5);
  EXPECT_DOUBLE_EQ(acc[2], 2.0 / 5);
  EXPECT_DOUBLE_EQ(acc[3], 3.0 / 5);
  EXPECT_DOUBLE_EQ(acc[4], 3.0 / 5);
  std::vector<Vec3f> nan_points = a;
  nan_points[3].x = NAN;
  EXPECT_TRUE(std::isnan(ChamferDistance(nan_points, a)));
}

TEST(Metrics, ChamferIsSymmetricMeanOfBothDirections) {
  // a: one point; b: that point and one 1 m away. a->b = 0, b->a = (0 + 1) / 2.
  const std::vector<Vec3f> a = {{0, 0, 0}}, b = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_NEAR(ChamferDistance(a, b), 0.25, 1e-12);
  EXPECT_NEAR(ChamferDistance(b, a), 0.25, 1e-12);
}

TEST(GripIntervals, OpenAtGraspCloseAfterTheFirstFreeFrame) {
  // free free grasp grasp free free grasp grasp(end)
  const std::vector<bool> g = {false, false, true, true, false, false, true, true};
  EXPECT_EQ(GripIntervals(g), (std::vector<int>{-1, -1, 0, 0, 0, -1, 1, 1}));
  EXPECT_EQ(GripIntervals({false, false}), (std::vector<int>{-1, -1}));
  EXPECT_EQ(GripIntervals({true}), (std::vector<int>{0}));
}

// A canonical sheet in NOCS: n x n vertices over [0.2, 0.8] x {0.5} x [0.2, 0.8].
void MakeSheet(int n, std::vector<Vec3f>* nocs, std::vector<int32_t>* faces) {
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k)
      nocs->push_back({0.2f + 0.6f * k / (n - 1), 0.5f, 0.2f + 0.6f * i / (n - 1)});
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k + 1 < n; ++k) {
      const int a = i * n + k;
      faces->insert(faces->end(), {a, a + 1, a + n, a + 1, a + n + 1, a + n});
    }
}

// The mesh tracker on a synthetic sheet lifted 1 cm per frame (motion along the surface normal;
// sliding within its own plane is unobservable from untextured points, for any tracker without
// appearance): every query point follows.
TEST(MeshTracker, FollowsALiftedSheet) {
  std::vector<Vec3f> nocs;
  std::vector<int32_t> faces;
  MakeSheet(21, &nocs, &faces);
  // Task space: NOCS x 1 m, lying at height 0.6 + 1 cm per frame.
  auto world = [](const Vec3f& q, int t) { return Vec3f(q.x, 0.6f + 0.01f * t, q.z); };
  Rng rng(4);
  auto frame = [&](int t) {
    TrackFrame f;
    for (int i = 0; i < 4000; ++i) {
      const Vec3f q(static_cast<float>(rng.Uniform(0.2, 0.8)), 0.5f,
                    static_cast<float>(rng.Uniform(0.2, 0.8)));
      f.points.push_back(world(q, t));
      f.gt_nocs.push_back(q);
    }
    return f;
  };
  std::vector<Vec3f> query;
  for (int i = 0; i < 500; ++i)
    query.push_back({static_cast<float>(rng.Uniform(0.25, 0.75)), 0.5f,
                     static_cast<float>(rng.Uniform(0.25, 0.75))});
  std::unique_ptr<Tracker> t = MakeMeshTracker();
  t->SetCanonicalMesh(nocs, faces);
  const TrackFrame f0 = frame(0);
  t->Init(f0, f0.gt_nocs, query);
  for (int step = 1; step <= 5; ++step) {
    TrackFrame f = frame(step);
    const std::vector<Vec3f> gt_nocs = f.gt_nocs;
    f.gt_nocs.clear();
    const TrackPrediction p = t->Track(f);
    std::vector<Vec3f> gt;
    for (const Vec3f& q : query) gt.push_back(world(q, step));
    EXPECT_LT(CorrespondenceDistance(p.surface, gt), 0.01) << "step " << step;
    EXPECT_LT(NocsDistance(p.nocs, gt_nocs, 1.0), 0.01) << "step " << step;
  }
}

// A sheet folded in half about a hinge, 9 degrees per frame (the moving edge travels 4.7 cm per
// frame): the moving half flips over onto the stationary one, which it then hides. The mesh
// tracker keeps the hidden half in place under the flipped one and ends nearer the truth than knn
// (both lag: closest points let the turning half slip towards the hinge).
TEST(MeshTracker, FollowsAFoldAndItsHiddenHalf) {
  std::vector<Vec3f> nocs;
  std::vector<int32_t> faces;
  MakeSheet(25, &nocs, &faces);
  // Task space: NOCS x 1 m at height 0.6; the half z > 0.5 turns about the hinge z = 0.5 (its
  // axis 5 mm above the sheet, so the folded layer ends 1 cm above the other).
  const int kFrames = 20;
  auto angle = [&](int t) { return 3.14159265 * t / kFrames; };
  auto world = [&](const Vec3f& q, int t) {
    if (q.z <= 0.5f) return Vec3f(q.x, 0.6f, q.z);
    const double d = q.z - 0.5, a = angle(t);
    return Vec3f(q.x, static_cast<float>(0.605 - 0.005 * std::cos(a) + d * std::sin(a)),
                 static_cast<float>(0.5 + d * std::cos(a)));
  };
  // Seen from above: a point of the stationary half under the folded one is hidden.
  auto visible = [&](const Vec3f& q, int t) {
    const double c = std::cos(angle(t));
    return q.z > 0.5f || c >= 0 || 0.5 - q.z > 0.3 * -c;
  };
  Rng rng(5);
  auto frame = [&](int t) {
    TrackFrame f;
    while (f.points.size() < 4000) {
      const Vec3f q(static_cast<float>(rng.Uniform(0.2, 0.8)), 0.5f,
                    static_cast<float>(rng.Uniform(0.2, 0.8)));
      if (!visible(q, t)) continue;
      f.points.push_back(world(q, t));
      f.gt_nocs.push_back(q);
    }
    return f;
  };
  std::vector<Vec3f> query;
  for (int i = 0; i < 500; ++i)
    query.push_back({static_cast<float>(rng.Uniform(0.22, 0.78)), 0.5f,
                     static_cast<float>(rng.Uniform(0.22, 0.78))});
  auto run = [&](const MeshTrackerOptions& o, const char* name = nullptr) {
    std::unique_ptr<Tracker> t = name ? MakeTracker(name) : MakeMeshTracker(o);
    t->SetCanonicalMesh(nocs, faces);
    const TrackFrame f0 = frame(0);
    t->Init(f0, f0.gt_nocs, query);
    double d_corr = 0;
    for (int step = 1; step <= kFrames; ++step) {
      TrackFrame f = frame(step);
      f.gt_nocs.clear();
      const TrackPrediction p = t->Track(f);
      std::vector<Vec3f> gt;
      for (const Vec3f& q : query) gt.push_back(world(q, step));
      d_corr = CorrespondenceDistance(p.surface, gt);
    }
    return d_corr;  // at the end of the fold
  };
  // Measured: 3.6 cm for the mesh tracker, 5.0 cm for knn, whose hidden half collapses onto
  // the visible points nearest in NOCS.
  const double mesh = run(MeshTrackerOptions{});
  const double knn = run({}, "knn");
  EXPECT_LT(mesh, 0.045);
  EXPECT_LT(mesh, 0.8 * knn);
}

}  // namespace
}  // namespace vrg
