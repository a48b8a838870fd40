#include "sim/episode_metrics.h"

#include <gtest/gtest.h>

#include "sim/garment_generator.h"

namespace vrg {
namespace {

SimModel Model(Category c, uint64_t seed = 1) {
  GarmentOptions g;
  g.category = c;
  g.seed = seed;
  return *CompileSimModel(*MakeProceduralGarment(g), DefaultClothSimOptions(c));
}

std::vector<Vec3d> Place(const SimModel& m, const Rigid3d& t) {
  std::vector<Vec3d> x(m.rest.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = t * m.rest[i];
  return x;
}

TEST(EpisodeMetricsTest, FlatGarmentHasFullCoverageAndZeroDistanceWhereverItLies) {
  for (Category c : AllCategories()) {
    SCOPED_TRACE(CategoryName(c));
    const SimModel m = Model(c);
    Rigid3d moved = FlatOnTable(m, 0.01);
    moved.rotation = Quatd::FromAxisAngle({0, 1, 0}, 0.7) * moved.rotation;
    moved.translation += Vec3d(0.1, 0, -0.2);
    const std::vector<Vec3d> x = Place(m, moved);
    EXPECT_NEAR(Coverage(m, x), 1.0, 0.01);
    const AlignmentResult a = AlignmentToFlat(m, x);
    EXPECT_LT(a.mean_distance_m, 1e-6);
    EXPECT_FALSE(a.mirrored);
  }
}

TEST(EpisodeMetricsTest, GarmentLyingBackUpMatchesTheMirroredGoal) {
  const SimModel m = Model(Category::kTshirt);
  // Turned over about the garment's vertical axis: back panel up, left and right swapped.
  Rigid3d flipped = FlatOnTable(m, 0.01);
  flipped.rotation = Quatd::FromAxisAngle({0, 0, 1}, M_PI) * flipped.rotation;
  const std::vector<Vec3d> x = Place(m, flipped);
  const AlignmentResult a = AlignmentToFlat(m, x);
  EXPECT_TRUE(a.mirrored);
  EXPECT_LT(a.mean_distance_m, 1e-6);
  EXPECT_NEAR(Coverage(m, x), 1.0, 0.01);
}

TEST(EpisodeMetricsTest, ExactHalfFoldHalvesCoverageAndPairsMeetAtTheGap) {
  for (Category c : AllCategories()) {
    SCOPED_TRACE(CategoryName(c));
    const SimModel m = Model(c);
    const Rigid3d lay = FlatOnTable(m, 0);
    std::vector<Vec3d> x = Place(m, lay);
    // Fold the wearer's left half (pattern x > 0) over the vertical centre line, rigidly: mirror
    // it across x = 0 (world x = pattern x when flat) and stack it 8 mm higher, turned over.
    const double gap = 0.008;
    double top = -INFINITY;
    for (const Vec3d& p : x) top = std::max(top, p.y);
    const std::vector<Vec3d> flat = x;
    for (size_t i = 0; i < x.size(); ++i) {
      if (m.rest[i].x > 0) x[i] = {-flat[i].x, top + gap + (top - flat[i].y), flat[i].z};
    }
    // The moving side is pattern x > 0: a line along -z through the centre has it on its left.
    const FoldPairs fold = MakeFoldPairs(m, {{0, 0}, {0, -1}});
    ASSERT_GT(fold.pairs.size(), m.rest.size() / 6);
    for (const auto& p : fold.pairs) EXPECT_GT(m.rest[p[0]].x, 0);
    EXPECT_NEAR(Coverage(m, x), 0.5, 0.03);
    // Pairs meet up to the gap plus the mirror mismatch of the (asymmetric) triangulation.
    EXPECT_NEAR(FoldPairDistance(fold, x), gap, 0.6 * m.mean_edge_m);
    EXPECT_GT(FoldPairDistance(fold, flat), 0.1) << "unfolded, the pairs are far apart";
    EXPECT_LT(StationaryDrift(fold, flat, x), 1e-12);
  }
}

TEST(EpisodeMetricsTest, NormalizedImprovement) {
  EXPECT_DOUBLE_EQ(NormalizedImprovement(0.4, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(NormalizedImprovement(0.4, 0.4), 0.0);
  EXPECT_NEAR(NormalizedImprovement(0.4, 0.7), 0.5, 1e-12);
  EXPECT_LT(NormalizedImprovement(0.6, 0.5), 0.0);
}

}  // namespace
}  // namespace vrg
