#include "sim/episodes/episode_metrics.h"

#include <gtest/gtest.h>

#include "sim/garment/garment_generator.h"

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

// The garment flat on the table with the wearer's left half (pattern x > 0) folded over the
// vertical centre line, rigidly: mirrored across x = 0 (world x = pattern x when flat) and stacked
// `gap` higher, turned over.
std::vector<Vec3d> ExactHalfFold(const SimModel& m, double gap) {
  const std::vector<Vec3d> flat = Place(m, FlatOnTable(m, 0));
  double top = -INFINITY;
  for (const Vec3d& p : flat) top = std::max(top, p.y);
  std::vector<Vec3d> x = flat;
  for (size_t i = 0; i < x.size(); ++i) {
    if (m.rest[i].x > 0) x[i] = {-flat[i].x, top + gap + (top - flat[i].y), flat[i].z};
  }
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

TEST(EpisodeMetricsTest, FlatGoalInPlaceIsWhereAFlatGarmentAlreadyLies) {
  const SimModel m = Model(Category::kTshirt);
  Rigid3d moved = FlatOnTable(m, 0);
  moved.rotation = Quatd::FromAxisAngle({0, 1, 0}, -0.4) * moved.rotation;
  moved.translation += Vec3d(-0.05, 0, 0.12);
  Rigid3d flipped = FlatOnTable(m, 0);
  flipped.rotation = Quatd::FromAxisAngle({0, 0, 1}, M_PI) * flipped.rotation;
  for (const Rigid3d& lay : {moved, flipped}) {
    const std::vector<Vec3d> x = Place(m, lay);
    const std::vector<Vec3d> goal = FlatGoalInPlace(m, x);
    ASSERT_EQ(goal.size(), x.size());
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      worst = std::max(worst, std::hypot(goal[i].x - x[i].x, goal[i].z - x[i].z));
    }
    EXPECT_LT(worst, 1e-6);
  }
  // A corner folded over onto the body (about a diagonal line): its vertices' goals lie where the
  // corner belongs.
  const Rigid3d lay = FlatOnTable(m, 0);
  std::vector<Vec3d> x = Place(m, lay);
  const std::vector<Vec3d> flat = x;
  Box3d box;
  for (const Vec3d& p : m.rest) box.Extend(p);
  // The corner (max x, max z: a sleeve's tip) beyond the line x + z = c, folded over that line.
  const double c = box.max.x + box.max.z - 0.45 * (box.Size().x + box.Size().z) / 2;
  auto beyond = [&](const Vec3d& p) { return p.x + p.z - c; };
  for (size_t i = 0; i < x.size(); ++i) {
    const double b = beyond(m.rest[i]);
    if (b > 0) x[i] = {flat[i].x - b, flat[i].y + 0.02, flat[i].z - b};
  }
  const std::vector<Vec3d> goal = FlatGoalInPlace(m, x);
  double folded = 0, kept = 0;
  int64_t n_folded = 0, n_kept = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double err = std::hypot(goal[i].x - flat[i].x, goal[i].z - flat[i].z);
    if (beyond(m.rest[i]) > 0) {
      folded += std::hypot(goal[i].x - x[i].x, goal[i].z - x[i].z);
      ++n_folded;
    } else {
      kept += err;
      ++n_kept;
    }
  }
  ASSERT_GT(n_folded, 10);
  ASSERT_LT(n_folded, static_cast<int64_t>(x.size()) / 10) << "a corner, not half the garment";
  // Least squares: the flap drags the fit by a few centimetres, far less than the flap is off.
  EXPECT_LT(kept / n_kept, 0.04);
  EXPECT_GT(folded / n_folded, 3 * kept / n_kept);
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
    const std::vector<Vec3d> flat = Place(m, FlatOnTable(m, 0));
    const double gap = 0.008;
    const std::vector<Vec3d> x = ExactHalfFold(m, gap);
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

TEST(EpisodeMetricsTest, FoldPairFitFindsTheSlideThatPutsAMisplacedFoldRight) {
  const SimModel m = Model(Category::kSkirt);
  const std::vector<Vec3d> exact = ExactHalfFold(m, 0.008);
  std::vector<Vec3d> x = exact;
  const FoldPairs fold = MakeFoldPairs(m, {{0, 0}, {0, -1}});
  const double exact_distance = FoldPairDistance(fold, exact);
  // The folded half lands 4 cm off in x, 2 cm in z and turned by 8 degrees about (0.1, 0.05).
  const double angle = 8 * M_PI / 180, c = std::cos(angle), s = std::sin(angle);
  const Vec2d pivot(0.1, 0.05), offset(0.04, -0.02);
  auto misplace = [&](const Vec3d& p) {
    const Vec2d q = Vec2d(p.x, p.z) - pivot;
    const Vec2d r = Vec2d(c * q.x - s * q.y, s * q.x + c * q.y) + pivot + offset;
    return Vec3d(r.x, p.y, r.y);
  };
  for (size_t i = 0; i < x.size(); ++i) {
    if (m.rest[i].x > 0) x[i] = misplace(exact[i]);
  }
  EXPECT_GT(FoldPairDistance(fold, x), exact_distance + 0.02);
  // The exact fold needs (almost) no slide: what is left is the mirror mismatch of the mesh.
  const FoldPairFit exact_fit = FitFoldPairs(fold, exact);
  EXPECT_LT(std::abs(exact_fit.angle_rad), 0.01);
  EXPECT_LT(Norm(exact_fit.translation), 0.3 * m.mean_edge_m);
  EXPECT_LE(exact_fit.residual_m, exact_distance + 1e-12);
  // Misplaced, the fit undoes the misplacement on top of that.
  const FoldPairFit fit = FitFoldPairs(fold, x);
  EXPECT_NEAR(fit.angle_rad, exact_fit.angle_rad - angle, 1e-9);
  EXPECT_NEAR(fit.residual_m, exact_fit.residual_m, 1e-9);
  for (const auto& p : fold.pairs) {
    const Vec2d moved = fit.Apply(Vec2d(x[p[0]].x, x[p[0]].z));
    const Vec2d want = exact_fit.Apply(Vec2d(exact[p[0]].x, exact[p[0]].z));
    EXPECT_NEAR(moved.x, want.x, 1e-9);
    EXPECT_NEAR(moved.y, want.y, 1e-9);
  }
}

TEST(EpisodeMetricsTest, ExactFoldsMirrorEachMovingSideAndQuarterTheGarment) {
  for (Category c : AllCategories()) {
    SCOPED_TRACE(CategoryName(c));
    const SimModel m = Model(c);
    Box3d box;
    for (const Vec3d& p : m.rest) box.Extend(p);
    const FoldLine lr{{0, 0}, {0, -1}}, ud{{0, 0.5 * (box.min.z + box.max.z)}, {1, 0}};
    // One fold: as the rigid half fold in the world (another raster grid: within a few cells).
    const double half = Coverage(m, ExactFolds(m, {lr}));
    EXPECT_NEAR(half, Coverage(m, ExactHalfFold(m, 0.008)), 0.01);
    EXPECT_NEAR(Coverage(m, ExactFolds(m, {})), 1.0, 0.01);
    const std::vector<Vec3d> x = ExactFolds(m, {lr, ud});
    // Everything ends on the stationary side of both lines, each pair of both folds together.
    for (const Vec3d& p : x) {
      EXPECT_LE(lr.Side({p.x, p.z}), 1e-12);
      EXPECT_LE(ud.Side({p.x, p.z}), 1e-12);
    }
    for (const FoldLine& line : {lr, ud}) {
      for (const auto& pair : MakeFoldPairs(m, line).pairs) {
        EXPECT_LT(std::hypot(x[pair[0]].x - x[pair[1]].x, x[pair[0]].z - x[pair[1]].z),
                  m.mean_edge_m);
      }
    }
    // Folded twice: about a quarter (more where the halves do not match, e.g. a Top's wider hem).
    const double quarter = Coverage(m, x);
    EXPECT_LT(quarter, half - 0.1);
    EXPECT_GT(quarter, 0.2);
    EXPECT_LT(quarter, 0.35);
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
