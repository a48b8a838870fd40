#include "sim/episodes/volunteer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <vector>

#include "core/time.h"
#include "sim/episodes/episode_metrics.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

// An episode of `task` with the task's default simulator options.
VolunteerOptions EpisodeOf(Task task, Category c, uint64_t seed, int vertices) {
  VolunteerOptions o;
  o.task = task;
  o.garment.category = c;
  o.garment.seed = seed;
  o.garment.target_vertices = vertices;
  o.sim = DefaultEpisodeSimOptions(c, task);
  return o;
}
VolunteerOptions Folding(Category c, uint64_t seed, int vertices = 900) {
  return EpisodeOf(Task::kFolding, c, seed, vertices);
}
VolunteerOptions Flattening(Category c, uint64_t seed, int vertices = 900) {
  return EpisodeOf(Task::kFlattening, c, seed, vertices);
}

// The episode's garment as the simulator compiles it, and the box of its rest pose (the pattern).
SimModel ModelOf(const VolunteerOptions& o) {
  return *CompileSimModel(*MakeProceduralGarment(o.garment), o.sim);
}
Box3d PatternBox(const SimModel& m) {
  Box3d box;
  for (const Vec3d& p : m.rest) box.Extend(p);
  return box;
}

TEST(VolunteerTest, FoldingKeepsLayersCloserThanFlattening) {
  // A fold lays layers on each other slowly; a fling would tunnel through layers this thin.
  for (Category c : {Category::kTshirt, Category::kSkirt}) {
    const ClothSimOptions base = DefaultClothSimOptions(c);
    const ClothSimOptions folding = DefaultEpisodeSimOptions(c, Task::kFolding);
    const ClothSimOptions flattening = DefaultEpisodeSimOptions(c, Task::kFlattening);
    EXPECT_EQ(folding.self_collision_thickness_m, kFoldingLayerThicknessM);
    EXPECT_LT(folding.self_collision_thickness_m, base.self_collision_thickness_m);
    EXPECT_EQ(flattening.self_collision_thickness_m, base.self_collision_thickness_m);
    EXPECT_EQ(folding.total_mass_kg, base.total_mass_kg) << "the category's mass is kept";
  }
}

TEST(VolunteerTest, AFoldedTshirtBendsSofterThanAFlungOne) {
  const ClothSimOptions base = DefaultClothSimOptions(Category::kTshirt);
  EXPECT_EQ(DefaultEpisodeSimOptions(Category::kTshirt, Task::kFolding).bend_stiffness,
            kFoldingTshirtBendStiffness);
  EXPECT_LT(kFoldingTshirtBendStiffness, base.bend_stiffness);
  EXPECT_EQ(DefaultEpisodeSimOptions(Category::kTshirt, Task::kFlattening).bend_stiffness,
            base.bend_stiffness);
  for (Category c : {Category::kTrousers, Category::kTop, Category::kSkirt}) {
    EXPECT_EQ(DefaultEpisodeSimOptions(c, Task::kFolding).bend_stiffness,
              DefaultClothSimOptions(c).bend_stiffness)
        << CategoryName(c) << " keeps its bending when folded";
  }
}

TEST(VolunteerTest, FoldingFoldsByTheCategoryRule) {
  for (Category c : {Category::kSkirt, Category::kTrousers}) {
    SCOPED_TRACE(CategoryName(c));
    auto r = RunEpisode(Folding(c, 0));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->folds.size(), 2u) << "left-right, then up-down";
    EXPECT_EQ(r->folds[0].name, "left-right");
    EXPECT_EQ(r->folds[1].name, "up-down");
    EXPECT_NEAR(r->coverage_start, 1.0, 0.02);
    for (const FoldStepResult& f : r->folds) {
      EXPECT_TRUE(f.grasped) << f.name << ": both hands held the cloth while carrying";
      EXPECT_GT(f.pairs, 20) << f.name;
    }
    // The first fold halves the garment; the second, a folded stack at this resolution, may drag
    // the whole stack along, but never spreads it out again.
    EXPECT_LT(r->folds[0].coverage_after, 0.75);
    EXPECT_LT(r->folds[1].coverage_after, r->folds[0].coverage_after + 0.05);
    EXPECT_LT(r->coverage_final, 0.6);
    EXPECT_FALSE(r->stats.nan_detected);
    EXPECT_EQ(r->stats.below_table_nodes, 0);
    // Every grasp is released again (4 grasps and 4 releases for 2 bimanual actions).
    int grasps = 0, releases = 0;
    for (const SimEvent& e : r->events) (e.type == SimEventType::kGrasp ? grasps : releases)++;
    EXPECT_EQ(grasps, 4);
    EXPECT_EQ(releases, 4);
    EXPECT_EQ(r->key_frames.size(), 3u);
    // Each key frame's coverage: the first is the start, the last (after the last fold) the end.
    ASSERT_EQ(r->key_frame_coverage.size(), r->key_frames.size());
    EXPECT_EQ(r->key_frame_coverage.front(), r->coverage_start);
    EXPECT_EQ(r->key_frame_coverage.back(), r->coverage_final);
    EXPECT_EQ(r->key_frame_coverage[1], r->folds[0].coverage_after);
  }
}

// The up-down fold moves the half with the long straight edge: the hem, or Trousers' waistband
// (fold_wide_edge_share 1, the default); with 0 the other half; the other draws stay the same.
TEST(VolunteerTest, UpDownFoldsMoveTheHalfWithTheLongStraightEdge) {
  for (Category c : {Category::kTshirt, Category::kTrousers, Category::kTop, Category::kSkirt}) {
    for (uint64_t seed : {0, 1}) {
      SCOPED_TRACE(std::string(CategoryName(c)) + " seed " + std::to_string(seed));
      std::array<FoldLine, 2> first, last;
      for (int share = 0; share < 2; ++share) {
        VolunteerOptions o = Folding(c, seed, 300);
        o.fold_wide_edge_share = share;
        auto r = RunEpisode(o);
        ASSERT_TRUE(r.ok()) << r.status().ToString();
        first[share] = r->folds.front().line;
        last[share] = r->folds.back().line;
      }
      // Direction +x moves the top half down, -x the bottom half up.
      const bool waist_on_top = c == Category::kTrousers;
      EXPECT_EQ(last[1].direction.x > 0, waist_on_top) << "share 1: the long edge's half moves";
      EXPECT_EQ(last[0].direction.x > 0, !waist_on_top) << "share 0: the other half moves";
      EXPECT_EQ(first[0].point.x, first[1].point.x);
      EXPECT_EQ(first[0].direction.y, first[1].direction.y) << "the first fold is drawn the same";
    }
  }
  VolunteerOptions o;
  EXPECT_FALSE(SetVolunteerOption("fold_wide_edge_share=1.5", &o).ok());
  EXPECT_TRUE(SetVolunteerOption("fold_wide_edge_share=0.5", &o).ok());
  EXPECT_EQ(o.fold_wide_edge_share, 0.5);
}

// The folding targets (docs/EPISODES.md: every fold step's pairs within 3 cm, coverage after the
// last fold at most 0.35, sanity) on a fixed set of seeds at the default resolution: two per
// category, among the seeds that meet them (Trousers 1 and 2: seed 0's up-down fold lands at
// 3.2 cm). A guard against regressions, not a measurement: `scripts/sweep-episodes` measures.
TEST(VolunteerTest, FoldingMeetsItsTargetsOnAFixedSetOfSeeds) {
  for (const auto& [category, seed] : {std::pair{Category::kTshirt, 3},
                                       {Category::kTshirt, 29},
                                       {Category::kTrousers, 1},
                                       {Category::kTrousers, 2},
                                       {Category::kTop, 0},
                                       {Category::kTop, 1},
                                       {Category::kSkirt, 0},
                                       {Category::kSkirt, 2}}) {
    SCOPED_TRACE(std::string(CategoryName(category)) + " seed " + std::to_string(seed));
    auto r = RunEpisode(Folding(category, seed, GarmentOptions{}.target_vertices));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const FoldStepResult& f : r->folds) EXPECT_LE(f.pair_distance_m, 0.03) << f.name;
    EXPECT_LE(r->coverage_final, 0.35);
    EXPECT_TRUE(r->sanity_ok);
  }
}

TEST(VolunteerTest, LongSleevedTshirtFoldsSleevesThenTrunk) {
  VolunteerOptions o = Folding(Category::kTshirt, 0);
  o.garment.overrides = {{"long_sleeve", 1}};
  auto r = RunEpisode(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->folds.size(), 3u);
  EXPECT_EQ(r->folds[2].name, "trunk");
  EXPECT_LT(r->coverage_final, 0.6);
  // Each sleeve folds about a line just outside the body's side, the sleeve moving inwards.
  const double hw = ModelOf(o).garment.params.at("half_width");
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(r->folds[k].name);
    const FoldLine& line = r->folds[k].line;
    EXPECT_NEAR(std::abs(line.point.x), 1.075 * hw, 1e-12);
    EXPECT_GT(line.Side({2 * line.point.x, 0}), 0) << "the sleeve's side moves";
  }
  EXPECT_LT(r->folds[0].line.point.x * r->folds[1].line.point.x, 0) << "one sleeve each";
}

// Softer, a folded sleeve lies flatter on the chest: its crease and its cuff stand lower.
TEST(VolunteerTest, AFoldedSleeveLiesFlatterWithTheFoldingBending) {
  std::array<double, 2> height{};  // 95th percentile over the table after the first sleeve (m)
  for (int stiff = 0; stiff < 2; ++stiff) {
    VolunteerOptions o = Folding(Category::kTshirt, 0);
    o.garment.overrides = {{"long_sleeve", 1}};
    if (stiff) o.sim.bend_stiffness = DefaultClothSimOptions(Category::kTshirt).bend_stiffness;
    auto r = RunEpisode(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_GE(r->key_frames.size(), 2u);
    double table = INFINITY;
    for (const Vec3d& p : r->key_frames[0]) table = std::min(table, p.y);
    std::vector<double> up;
    for (const Vec3d& p : r->key_frames[1]) up.push_back(p.y - table);
    std::sort(up.begin(), up.end());
    height[stiff] = up[up.size() * 95 / 100];
  }
  EXPECT_LT(height[0], height[1] - 0.005)
      << "95th percentile height: " << height[0] << " m folding, " << height[1] << " m category";
}

// Each hand carries its grasp point to the vertex that the fold rule says it meets: the stationary
// vertex of its own panel at its mirror image in the pattern. Planned in the world instead, a
// stack's partner could be a vertex of another layer, and where the image fell off the garment (a
// Top's hem corners, folded up into its armholes) a seam vertex 5-11 cm away (docs/EPISODES.md).
TEST(VolunteerTest, EachGraspPointIsLaidOnTheVertexItMeetsInThePattern) {
  std::vector<double> misses;
  for (uint64_t seed : {2, 8}) {  // both fold bottom up; at the default resolution
    const VolunteerOptions o = Folding(Category::kTop, seed, 2000);
    auto r = RunEpisode(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    const SimModel m = ModelOf(o);
    std::vector<int32_t> grasped;
    for (const SimEvent& e : r->events)
      if (e.type == SimEventType::kGrasp) grasped.push_back(e.vertex);
    ASSERT_EQ(grasped.size(), 2 * r->folds.size()) << "no regrasps on these seeds";
    for (size_t k = 0; k < r->folds.size(); ++k) {
      const std::vector<Vec3d>& after = r->key_frames[k + 1];
      for (int h = 0; h < 2; ++h) {
        const int32_t g = grasped[2 * k + h];
        const Panel panel =
            m.garment.vertex_panel[g] == Panel::kBack ? Panel::kBack : Panel::kFront;
        int32_t partner = -1;
        for (const auto& pair : MakeFoldPairs(m, r->folds[k].line, panel).pairs)
          if (pair[0] == g) partner = pair[1];
        ASSERT_GE(partner, 0) << "seed " << seed << ", " << r->folds[k].name << ": vertex " << g
                              << " meets nothing";
        misses.push_back(std::hypot(after[g].x - after[partner].x, after[g].z - after[partner].z));
      }
    }
  }
  std::sort(misses.begin(), misses.end());
  // Horizontal distance after each fold (m): every grasp point lands near its partner.
  EXPECT_LT(misses[misses.size() / 2], 0.025);
  EXPECT_LT(misses.back(), 0.035);
}

// The second fold carries a folded stack. Lifted and laid down as a single layer is (fold_swing 0,
// here with fold_lift 0.35), the stiff stack pushes its crease ahead and drags the stationary half
// across the table; swung about the crease, it is laid over. Both ways on the same episodes: the
// swing must drag the other half less and lay the stack closer to where the fold rule says.
// (Lifted straight up, fold_lift 1, the stack lands about as close as swung on these episodes, and
// still drags the other half more.)
TEST(VolunteerTest, AFoldedStackIsSwungOverItsCreaseNotDraggedAcrossTheTable) {
  double drift[2] = {0, 0}, pairs[2] = {0, 0};
  int episodes = 0;
  for (Category c : {Category::kTop, Category::kSkirt}) {
    for (uint64_t seed : {0, 1, 2}) {
      SCOPED_TRACE(std::string(CategoryName(c)) + " seed " + std::to_string(seed));
      for (int swing = 0; swing < 2; ++swing) {
        VolunteerOptions o = Folding(c, seed);
        if (!swing) {
          o.fold_swing = 0;
          o.fold_lift = 0.35;
        }
        auto r = RunEpisode(o);
        ASSERT_TRUE(r.ok()) << r.status().ToString();
        ASSERT_EQ(r->folds.size(), 2u);
        drift[swing] += r->folds[1].stationary_drift_m;
        pairs[swing] += r->folds[1].pair_distance_m;
      }
      ++episodes;
    }
  }
  EXPECT_LT(drift[1], 0.7 * drift[0])
      << "mean drift of the stationary half, lifted and laid " << drift[0] / episodes
      << " m, swing " << drift[1] / episodes << " m";
  EXPECT_LT(pairs[1], pairs[0]) << "mean second-fold pair distance, lifted and laid "
                                << pairs[0] / episodes << " m, swing " << pairs[1] / episodes
                                << " m";
}

// Watches the first fold ("fold left-right"): how far the left hand's pinch point rises above
// where it picked the cloth up, and the held vertex's distance from the fold line (x = 0) in the
// pattern. (The vertex itself turns about the pinch point with a hinged pinch.)
class FirstFoldLift : public SubstepRunner {
 public:
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override {
    VRG_RETURN_IF_ERROR(Step(model, hands, state));
    const HandGrasp& g = state->grasp(HandSide::kLeft);
    if (phase_ == "fold left-right" && g.count > 0) {
      const double y =
          0.5 * (hands[0].JointPosition(kThumbTip).y + hands[0].JointPosition(kIndexTip).y);
      if (from_crease_m == 0) {
        from_crease_m = std::abs(model.rest[g.nodes[0]].x);
        picked_up_y = y;
      }
      rise_m = std::max(rise_m, y - picked_up_y);
    }
    return Status::Ok();
  }
  void Phase(const std::string& name, int64_t) override { phase_ = name; }
  double rise_m = 0, from_crease_m = 0, picked_up_y = 0;

 private:
  std::string phase_;
};

TEST(VolunteerTest, AFirstFoldIsLiftedOverTheCreaseOrCarriedAlongALowArc) {
  // fold_lift f lifts the grasp points on a quarter turn about the crease, the radius shrinking
  // from their distance r0 from it to f r0 straight above it; 1 (the default) keeps r0, straight up
  // over the crease; 0 carries them along the low parabola (apex 5 cm + a quarter of the carry, ~2
  // r0). What is checked is the carry itself: how high it goes. The crease is half-way to where the
  // partner is now, which the lifted layer pulls 1-2 cm towards it, so the hand rises up to ~7 %
  // less than from r0 in the pattern.
  for (Category c : {Category::kTop, Category::kSkirt}) {
    for (uint64_t seed : {0, 1}) {
      for (const char* lift : {"", "0.35", "0"}) {
        SCOPED_TRACE(std::string(CategoryName(c)) + " seed " + std::to_string(seed) +
                     " fold_lift " + (*lift ? lift : "default"));
        VolunteerOptions o = Folding(c, seed);
        if (*lift) {
          ASSERT_TRUE(SetVolunteerOption(std::string("fold_lift=") + lift, &o).ok());
        }
        FirstFoldLift runner;
        auto r = RunEpisode(o, &runner);
        ASSERT_TRUE(r.ok()) << r.status().ToString();
        ASSERT_EQ(r->folds.size(), 2u);
        const double r0 = runner.from_crease_m;
        if (o.fold_lift > 0) {
          // On the quarter turn the height is r0 s (1 - (1 - f) s), s = sin(angle): highest at
          // s = min(1, 1 / (2 (1 - f))): r0 for f = 1, r0 / (4 (1 - f)) for f <= 0.5.
          const double s = o.fold_lift > 0.5 ? 1.0 : 1 / (2 * (1 - o.fold_lift));
          const double rise = r0 * s * (1 - (1 - o.fold_lift) * s);
          EXPECT_GT(runner.rise_m, 0.9 * rise - 0.005) << "grasp point " << r0 << " m out";
          EXPECT_LT(runner.rise_m, rise + 0.005) << "grasp point " << r0 << " m out";
        } else {
          // The apex is 5 cm + a quarter of the longer hand's carry, at least 2 r0 (measured 2-3
          // cm more than 5 cm + r0 / 2).
          EXPECT_GT(runner.rise_m, 0.05 + 0.5 * r0 - 0.01) << "grasp point " << r0 << " m out";
          EXPECT_LT(runner.rise_m, 0.05 + 0.5 * r0 + 0.04) << "grasp point " << r0 << " m out";
        }
      }
    }
  }
  VolunteerOptions o;
  const Status bad = SetVolunteerOption("fold_lift=1.5", &o);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("fold_lift"), std::string::npos) << bad.message();
}

TEST(VolunteerTest, EpisodesAreDeterministic) {
  const VolunteerOptions o = Folding(Category::kSkirt, 5, 600);
  auto a = RunEpisode(o);
  auto b = RunEpisode(o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->key_frames.back() == b->key_frames.back());
  EXPECT_EQ(a->coverage_final, b->coverage_final);
  // Another seed folds another way (side and grasp points vary).
  auto c = RunEpisode(Folding(Category::kSkirt, 6, 600));
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->key_frames.back() == a->key_frames.back());
}

TEST(VolunteerTest, FlatteningLiftsFlingsAndSpreadsTheGarment) {
  // The first four dropped Tshirts and Trousers (seed 1 lands flat and needs no fling). A fling is
  // chaotic: not every one helps (at 900 vertices, normalised improvement 0.86, 0.85, 0.72, 0.92
  // for the Tshirts and 0.16, 0.83, 0.86, 0.82 for the Trousers), but most spread the garment out.
  int improved = 0;
  std::vector<double> ni;
  for (const auto& [category, seed] : {std::pair{Category::kTshirt, 0},
                                       {Category::kTshirt, 2},
                                       {Category::kTshirt, 3},
                                       {Category::kTshirt, 4},
                                       {Category::kTrousers, 0},
                                       {Category::kTrousers, 2},
                                       {Category::kTrousers, 3},
                                       {Category::kTrousers, 4}}) {
    SCOPED_TRACE(std::string(CategoryName(category)) + " seed " + std::to_string(seed));
    VolunteerOptions o = Flattening(category, seed);
    auto r = RunEpisode(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_LT(r->coverage_start, 0.8) << "dropped from the air it lands crumpled";
    improved += r->coverage_final > r->coverage_start + 0.05;
    ni.push_back(r->normalized_improvement);
    EXPECT_GE(r->key_frames.size(), 2u) << "start and at least one fling";
    // Every fling grasps with both hands (a missed grasp may leave one) and releases again.
    int grasps = 0, releases = 0;
    for (const SimEvent& e : r->events) (e.type == SimEventType::kGrasp ? grasps : releases)++;
    EXPECT_GE(grasps, 2);
    EXPECT_EQ(grasps, releases);
    EXPECT_FALSE(r->stats.nan_detected);
    EXPECT_EQ(r->stats.below_table_nodes, 0);
  }
  EXPECT_GE(improved, 5) << "of 8";
  double mean = 0;
  for (double x : ni) mean += x / ni.size();
  EXPECT_GT(mean, 0.3) << "mean normalised improvement";
}

// Stops an episode at its second grasp event (both hands have taken the first fold's edge).
class FirstTwoGrasps : public SubstepRunner {
 public:
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override {
    VRG_RETURN_IF_ERROR(Step(model, hands, state));
    for (const SimEvent& e : state->events()) {
      if (e.type == SimEventType::kGrasp) vertices.push_back(e.vertex);
    }
    return vertices.size() >= 2 ? Status::Internal("both grasped") : Status::Ok();
  }
  std::vector<int32_t> vertices;
};

TEST(VolunteerTest, FoldGraspSpreadSetsHowFarApartTheHandsTakeTheEdge) {
  // The first fold's two grasps, spread 0.3 vs 0.8 of the far edge; 0 is the category's default.
  auto grasp_gap = [](Category c, double spread) {
    VolunteerOptions o = Folding(c, 0);
    EXPECT_TRUE(SetVolunteerOption("fold_grasp_spread=" + std::to_string(spread), &o).ok());
    FirstTwoGrasps runner;
    (void)RunEpisode(o, &runner);  // stopped once both hands hold the edge
    const std::vector<int32_t>& v = runner.vertices;
    EXPECT_EQ(v.size(), 2u);
    const SimModel m = ModelOf(o);
    return v.size() < 2 ? 0.0 : Norm(m.rest[v[0]] - m.rest[v[1]]);
  };
  const double narrow = grasp_gap(Category::kTrousers, 0.3);
  const double wide = grasp_gap(Category::kTrousers, 0.8);
  EXPECT_GT(wide, narrow + 0.2) << "Trousers' far edge is a 1 m leg";
  EXPECT_EQ(grasp_gap(Category::kTrousers, 0), wide) << "Trousers are taken near the leg's ends";
  EXPECT_EQ(grasp_gap(Category::kTop, 0), grasp_gap(Category::kTop, 0.5)) << "others at 0.5";
  VolunteerOptions o;
  const Status bad = SetVolunteerOption("fold_grasp_spread=0.9", &o);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("fold_grasp_spread"), std::string::npos) << bad.message();
}

// The first fold's two grasp vertices (FirstTwoGrasps), in the rest pose, and the garment.
struct FirstGrasps {
  SimModel model;
  std::array<Vec3d, 2> rest{};
};
FirstGrasps FirstFoldGrasps(const VolunteerOptions& o) {
  FirstTwoGrasps runner;
  (void)RunEpisode(o, &runner);  // stopped once both hands hold the edge
  FirstGrasps g{ModelOf(o), {}};
  EXPECT_EQ(runner.vertices.size(), 2u);
  for (size_t h = 0; h < 2 && h < runner.vertices.size(); ++h)
    g.rest[h] = g.model.rest[runner.vertices[h]];
  return g;
}

// A long-sleeved Tshirt's sleeve is taken by the two corners of its cuff. Spread over the whole
// sleeve's extent instead, both hands of these seeds come down on the cuff's lower corner, 3 and 5
// cm apart, and the sleeve lands 5 cm off.
TEST(VolunteerTest, ASleeveIsTakenByTheCornersOfItsCuff) {
  for (uint64_t seed : {66, 77}) {  // long-sleeved; at the default resolution
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FirstGrasps g = FirstFoldGrasps(Folding(Category::kTshirt, seed, 2000));
    ASSERT_EQ(g.model.garment.params.at("long_sleeve"), 1);
    const double line_x = 1.075 * g.model.garment.params.at("half_width");
    const double side = g.rest[0].x > 0 ? 1 : -1;
    ASSERT_GT(g.rest[1].x * side, 0) << "both on one sleeve";
    // The sleeve's far fifth beyond its fold line: its extent along the line (z).
    double far = 0;
    for (const Vec3d& p : g.model.rest) far = std::max(far, side * p.x - line_x);
    double zmin = INFINITY, zmax = -INFINITY;
    for (const Vec3d& p : g.model.rest) {
      if (side * p.x - line_x < 0.8 * far) continue;
      zmin = std::min(zmin, p.z);
      zmax = std::max(zmax, p.z);
    }
    for (int h = 0; h < 2; ++h) EXPECT_GT(side * g.rest[h].x - line_x, 0.75 * far) << "hand " << h;
    EXPECT_GT(std::abs(g.rest[0].z - g.rest[1].z), 0.6 * (zmax - zmin))
        << "cuff " << (zmax - zmin) << " m wide along the line";
  }
}

// A long-sleeved Tshirt's second sleeve is lifted straight up over its crease (fold_lift 1) and
// laid onto the first, which stays where it lies. Lifted to 0.35 of its reach, the hanging sleeve
// slides across the first as it comes down and drags it 7-9 cm along on these seeds.
TEST(VolunteerTest, ASecondSleeveIsLaidWithoutDraggingTheFirst) {
  for (uint64_t seed : {5, 38}) {  // long-sleeved; at the default resolution
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::array<double, 2> dragged{};  // the first sleeve's mean horizontal displacement (m)
    for (int low = 0; low < 2; ++low) {
      VolunteerOptions o = Folding(Category::kTshirt, seed, 2000);
      if (low) o.fold_lift = 0.35;
      const SimModel m = ModelOf(o);
      ASSERT_EQ(m.garment.params.at("long_sleeve"), 1);
      auto r = RunEpisode(o);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      ASSERT_EQ(r->folds.size(), 3u);
      ASSERT_EQ(r->key_frame_names[1], "after " + r->folds[0].name);
      ASSERT_EQ(r->key_frame_names[2], "after " + r->folds[1].name);
      const std::vector<Vec3d>&laid = r->key_frames[1], &after = r->key_frames[2];
      int n = 0;
      for (size_t i = 0; i < m.rest.size(); ++i) {
        if (r->folds[0].line.Side(Vec2d(m.rest[i].x, m.rest[i].z)) <= 0) continue;
        dragged[low] += std::hypot(after[i].x - laid[i].x, after[i].z - laid[i].z);
        ++n;
      }
      ASSERT_GT(n, 0);
      dragged[low] /= n;
    }
    EXPECT_LT(dragged[0], 0.04) << "lifted to 0.35: " << dragged[1] << " m";
    EXPECT_LT(dragged[0], 0.5 * dragged[1]) << "lifted to 0.35: " << dragged[1] << " m";
  }
}

// A Tshirt folded left-right is taken near the corner of its hem by the lower hand (10-20 % of the
// side's height up from the hem), and near its shoulder by the other (65-85 %). With the lower
// hand 30 % up, these seeds' folds miss by 4-5 cm.
TEST(VolunteerTest, ATshirtFoldedLeftRightIsTakenNearItsHemCorner) {
  for (uint64_t seed : {8, 28}) {  // short-sleeved; at the default resolution
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FirstGrasps g = FirstFoldGrasps(Folding(Category::kTshirt, seed, 2000));
    ASSERT_EQ(g.model.garment.params.at("long_sleeve"), 0);
    const Box3d box = PatternBox(g.model);
    std::array<double, 2> up{};  // of the pattern's height
    for (int h = 0; h < 2; ++h) up[h] = (g.rest[h].z - box.min.z) / (box.max.z - box.min.z);
    std::sort(up.begin(), up.end());
    EXPECT_LT(up[0], 0.21);
    EXPECT_GT(up[1], 0.6);
  }
}

// Watches the second fold ("fold up-down"): the positions when a hand first holds cloth, and the
// vertex it holds nearest its pinch point (the grasp vertex); stops the episode there.
class SecondFoldGrasp : public SubstepRunner {
 public:
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override {
    VRG_RETURN_IF_ERROR(Step(model, hands, state));
    const HandGrasp& g = state->grasp(HandSide::kLeft);
    if (phase_ != "fold up-down" || g.count == 0) return Status::Ok();
    vertex = g.nodes[0];
    positions = state->positions();
    return Status::Internal("grasped");
  }
  void Phase(const std::string& name, int64_t) override { phase_ = name; }
  int32_t vertex = -1;
  std::vector<Vec3d> positions;

 private:
  std::string phase_;
};

// How far in from the moving half's far edge the left hand takes the second fold, and the half's
// depth (m). The moving half is the rest pose's top or bottom half (up-down about the middle); both
// are measured in the world, along the line from the other half's centroid to its own.
struct GraspDepth {
  double in_from_edge = 0, depth = 0;
};
GraspDepth SecondFoldGraspDepth(const VolunteerOptions& o) {
  SecondFoldGrasp runner;
  (void)RunEpisode(o, &runner);  // stopped at the grasp
  EXPECT_GE(runner.vertex, 0);
  if (runner.vertex < 0) return {};
  const SimModel m = ModelOf(o);
  const double zmid = 0.5 * (PatternBox(m).min.z + PatternBox(m).max.z);
  const bool top_half = m.rest[runner.vertex].z > zmid;
  Vec3d moving(0, 0, 0), other(0, 0, 0);
  int n_moving = 0;
  for (size_t i = 0; i < m.rest.size(); ++i) {
    const bool moves = (m.rest[i].z > zmid) == top_half;
    (moves ? moving : other) += runner.positions[i];
    n_moving += moves;
  }
  moving = moving / n_moving;
  other = other / static_cast<double>(m.rest.size() - n_moving);
  Vec3d dir = moving - other;
  dir.y = 0;
  dir = dir / Norm(dir);
  double far = -INFINITY, near = INFINITY;
  for (size_t i = 0; i < m.rest.size(); ++i) {
    if ((m.rest[i].z > zmid) != top_half) continue;
    far = std::max(far, Dot(runner.positions[i], dir));
    near = std::min(near, Dot(runner.positions[i], dir));
  }
  return {far - Dot(runner.positions[runner.vertex], dir), far - near};
}

TEST(VolunteerTest, AFoldedStackIsTakenByItsFarEdge) {
  // The second fold's grasp vertex: with fold_stack_grasp_inset 0 (and no taper) on the far edge
  // of the moving half as it lies folded, with an inset of 0.2 a fifth of the half's depth in.
  // Both fold their waist down, a straight edge (a Skirt's hem is an arc, whose farthest point
  // lies elsewhere along the line than the hands).
  for (Category c : {Category::kSkirt, Category::kTrousers}) {
    SCOPED_TRACE(CategoryName(c));
    GraspDepth at[2];
    for (int inset = 0; inset < 2; ++inset) {
      VolunteerOptions o = Folding(c, 0);
      o.fold_stack_taper = 0;
      o.fold_wide_edge_share = c == Category::kTrousers ? 1 : 0;
      ASSERT_TRUE(
          SetVolunteerOption(inset ? "fold_stack_grasp_inset=0.2" : "fold_stack_grasp_inset=0", &o)
              .ok());
      at[inset] = SecondFoldGraspDepth(o);
    }
    EXPECT_LT(at[0].in_from_edge, 0.02) << "on the edge";
    // (A fifth of the depth along the line that PlanFold estimates, the vertex nearest that point.)
    EXPECT_GT(at[1].in_from_edge, 0.15 * at[1].depth) << "a fifth in: " << 0.2 * at[1].depth;
  }
  VolunteerOptions o;
  const Status bad = SetVolunteerOption("fold_stack_grasp_inset=0.3", &o);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("fold_stack_grasp_inset"), std::string::npos) << bad.message();
}

TEST(VolunteerTest, AStackNarrowingAwayFromItsCreaseIsTakenOnItsWidePart) {
  // Top seed 5 folded top down (not its hem up, fold_wide_edge_share 0): its far fifth (straps,
  // armholes) is narrower than the rest, so the hands reach past the straps onto the body. Skirt
  // seed 1 folds its hem up: wider at the far end, so the taper changes nothing there.
  GraspDepth top[2], skirt[2];
  for (int taper = 0; taper < 2; ++taper) {
    VolunteerOptions o = Folding(Category::kTop, 5);
    o.fold_wide_edge_share = 0;
    o.fold_stack_taper = taper ? 0.3 : 0;
    top[taper] = SecondFoldGraspDepth(o);
    o = Folding(Category::kSkirt, 1);
    o.fold_stack_taper = taper ? 0.3 : 0;
    skirt[taper] = SecondFoldGraspDepth(o);
  }
  // (Measured from the strap tips, the farthest points: the hands take the edge beside them.)
  EXPECT_GT(top[1].in_from_edge, top[0].in_from_edge + 0.08 * top[1].depth)
      << "with the taper, further in on the body: " << top[0].in_from_edge << " -> "
      << top[1].in_from_edge;
  EXPECT_EQ(skirt[1].in_from_edge, skirt[0].in_from_edge);
  VolunteerOptions o;
  EXPECT_FALSE(SetVolunteerOption("fold_stack_taper=1.5", &o).ok());
  EXPECT_TRUE(SetVolunteerOption("fold_stack_taper=0", &o).ok());
  EXPECT_EQ(o.fold_stack_taper, 0);
}

TEST(VolunteerTest, FlingLaySpeedSetsHowLongTheHandsTakeToLayTheGarmentDown) {
  // The same Trousers episode at two lay speeds is identical up to the first lay-down, so the
  // first release comes later by the difference in lay time: the hands' path (back and down from
  // the stretch height, which for a 1 m garment is its length) over each speed.
  auto first_release_s = [](double speed) {
    VolunteerOptions o = Flattening(Category::kTrousers, 0);
    EXPECT_TRUE(SetVolunteerOption("fling_lay_speed_mps=" + std::to_string(speed), &o).ok());
    auto r = RunEpisode(o);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    for (const SimEvent& e : r->events) {
      if (e.type == SimEventType::kRelease) return NsToSeconds(e.time_ns);
    }
    ADD_FAILURE() << "no release";
    return 0.0;
  };
  VolunteerOptions o = Folding(Category::kTrousers, 0);
  const Box3d pattern = PatternBox(ModelOf(o));
  const double h = std::max(0.6, pattern.Size().z);
  ASSERT_GT(h, 0.8) << "Trousers are long";
  const double path = std::hypot(h - 0.03, h - 0.05);
  const double expected = path / 0.6 - path / 1.2;
  EXPECT_NEAR(first_release_s(0.6) - first_release_s(1.2), expected, 2.0 / 240);
  const Status bad = SetVolunteerOption("fling_lay_speed_mps=0.1", &o);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("fling_lay_speed_mps"), std::string::npos) << bad.message();
}

TEST(VolunteerTest, LaterFlingsTakeTheWaistOfTrousersAndTheHemOfTops) {
  // The second fling's two grasps (grasp events 3 and 4: these drops need no tidy first) lie near
  // the top edge of the pattern for Trousers and near the hem for a Top, one on each side.
  for (const auto& [category, seed, hem] :
       {std::tuple{Category::kTrousers, 2, false}, {Category::kTop, 4, true}}) {
    SCOPED_TRACE(CategoryName(category));
    VolunteerOptions o = Flattening(category, seed);
    auto r = RunEpisode(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    std::vector<int32_t> v;
    for (const SimEvent& e : r->events) {
      if (e.type == SimEventType::kGrasp) v.push_back(e.vertex);
    }
    ASSERT_GE(v.size(), 4u) << "two flings";
    const SimModel m = ModelOf(o);
    const Box3d pattern = PatternBox(m);
    const double edge_z = hem ? pattern.min.z : pattern.max.z;
    for (int k = 2; k < 4; ++k) {
      EXPECT_LT(std::abs(m.rest[v[k]].z - edge_z), 0.15 * pattern.Size().z) << "grasp " << k;
    }
    EXPECT_LT((m.rest[v[2]].x - pattern.Center().x) * (m.rest[v[3]].x - pattern.Center().x), 0)
        << "one corner on each side";
  }
}

// Watches the first fling: the distance between the two hands' held vertices, over their rest
// distance, on the last substep both hold the garment (stretched, laid down, not yet let go).
// Stops the episode once the fling is over (a garment flat after it ends the episode anyway).
class FirstFlingStretch : public SubstepRunner {
 public:
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override {
    if (phase_ == "fling 1") {
      const HandGrasp& l = state->grasp(HandSide::kLeft);
      const HandGrasp& r = state->grasp(HandSide::kRight);
      if (l.count > 0 && r.count > 0) {
        const int32_t a = l.nodes[0], b = r.nodes[0];
        ratio = Norm(state->positions()[a] - state->positions()[b]) /
                Norm(model.rest[a] - model.rest[b]);
      }
    } else if (ratio > 0) {
      return Status::Internal("first fling done");
    }
    return Step(model, hands, state);
  }
  void Phase(const std::string& name, int64_t) override { phase_ = name; }
  double ratio = 0;

 private:
  std::string phase_;
};

double FirstFlingStretchOf(const VolunteerOptions& o) {
  FirstFlingStretch runner;
  (void)RunEpisode(o, &runner);  // stopped after the first fling, or done by then
  EXPECT_GT(runner.ratio, 0) << "no fling";
  return runner.ratio;
}

TEST(VolunteerTest, AMisspeltOptionNameListsTheVolunteerOptionsToo) {
  VolunteerOptions o;
  const Status misspelt = SetVolunteerOption("fling_strech=1.0", &o);
  EXPECT_NE(misspelt.message().find("unknown sim option 'fling_strech'"), std::string::npos)
      << misspelt.message();
  EXPECT_NE(misspelt.message().find("volunteer options: hand_speed_mps"), std::string::npos)
      << misspelt.message();
  EXPECT_NE(misspelt.message().find("fling_stretch"), std::string::npos) << misspelt.message();
}

TEST(VolunteerTest, FlingStretchesItsTwoPointsToTheCategorysFraction) {
  VolunteerOptions tshirt = Flattening(Category::kTshirt, 0);
  VolunteerOptions slack = tshirt, taut = tshirt;
  ASSERT_TRUE(SetVolunteerOption("fling_stretch=0.7", &slack).ok());
  ASSERT_TRUE(SetVolunteerOption("fling_stretch=1.0", &taut).ok());
  EXPECT_FALSE(SetVolunteerOption("fling_stretch=1.5", &taut).ok());
  // The held vertices sit within a few centimetres of the points the hands were aimed at.
  const double at_slack = FirstFlingStretchOf(slack), at_taut = FirstFlingStretchOf(taut);
  EXPECT_NEAR(at_slack, 0.7, 0.04);
  EXPECT_NEAR(at_taut, 1.0, 0.04);
  EXPECT_EQ(FirstFlingStretchOf(tshirt), at_taut) << "a Tshirt is stretched taut by default";
  VolunteerOptions trousers = Flattening(Category::kTrousers, 0);
  EXPECT_NEAR(FirstFlingStretchOf(trousers), 1.0, 0.04) << "so are Trousers, by the waist";
  VolunteerOptions top = Flattening(Category::kTop, 0);
  VolunteerOptions top_09 = top;
  ASSERT_TRUE(SetVolunteerOption("fling_stretch=0.9", &top_09).ok());
  const double top_default = FirstFlingStretchOf(top);
  EXPECT_NEAR(top_default, 0.9, 0.04);
  EXPECT_EQ(top_default, FirstFlingStretchOf(top_09))
      << "Tops (and Skirts), held by the hem, to 0.9";
}

TEST(VolunteerTest, FlatteningAlwaysLiftsAndFlingsTheGarmentFirst) {
  // The paper's protocol, however the garment landed: drops that land nearly flat (coverage
  // 0.7-0.9 at 900 vertices: Tshirt 7, Top 8) or flat (Tshirt 1) are lifted by a point and flung
  // before anything else, the right hand grasping first.
  for (const auto& [category, seed] :
       {std::pair{Category::kTshirt, 7}, {Category::kTop, 8}, {Category::kTshirt, 1}}) {
    SCOPED_TRACE(std::string(CategoryName(category)) + " seed " + std::to_string(seed));
    VolunteerOptions o = Flattening(category, seed);
    auto r = RunEpisode(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_GE(r->coverage_start, 0.7) << "pick another seed: this one lands crumpled";
    ASSERT_GE(r->key_frame_names.size(), 2u);
    EXPECT_EQ(r->key_frame_names[0], "start");
    EXPECT_EQ(r->key_frame_names[1], "after fling 1");
    ASSERT_FALSE(r->events.empty());
    EXPECT_EQ(r->events[0].type, SimEventType::kGrasp);
    EXPECT_EQ(r->events[0].hand, HandSide::kRight);
    EXPECT_TRUE(r->sanity_ok);
  }
}

TEST(VolunteerTest, FlatteningFlingsAgainAfterTheTidyUpToFiveTimes) {
  // A Top that three flings and a tidy leave short of flat (900 vertices):
  // it is flung a fourth and a fifth time, each fling followed by a tidy, and stops once flat.
  VolunteerOptions o = Flattening(Category::kTop, 7);
  auto r = RunEpisode(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->key_frame_names.size(), r->key_frame_coverage.size());
  int flings = 0;
  bool tidied_since_fling = false;
  for (size_t k = 0; k < r->key_frame_names.size(); ++k) {
    const std::string& name = r->key_frame_names[k];
    if (name.rfind("after fling", 0) == 0) {
      ++flings;
      ASSERT_GT(k, 0u);
      EXPECT_LT(r->key_frame_coverage[k - 1], 0.9) << "flung although flat, before " << name;
      if (flings > 3 && r->key_frame_coverage[k - 1] >= 0.7) {  // a tidy acts from 0.7
        EXPECT_TRUE(tidied_since_fling) << "no tidy before " << name;
      }
      tidied_since_fling = false;
    } else if (name.rfind("after tidy", 0) == 0) {
      tidied_since_fling = true;
    }
  }
  ASSERT_GE(flings, 4) << "pick another seed: this one is flat within three flings";
  EXPECT_LE(flings, 5);
  if (flings < 5) {
    EXPECT_GE(r->coverage_final, 0.9) << "stopped flinging short of flat";
  }
  EXPECT_TRUE(r->sanity_ok);
}

}  // namespace

TEST(VolunteerTest, StrainLimitKeepsAFoldedStackFromHoldingLinksStretched) {
  // Folding presses layers onto the table, where Bullet's contact friction cancels its own link
  // corrections, so a folded stack would keep links stretched. Skirt and Top seeds 0-2 at 900
  // vertices, final max strain without / with the limit: Skirt 1.72 / 1.59, 2.23 / 1.44,
  // 2.16 / 1.36; Top 2.63 / 1.65, 2.41 / 1.44, 1.94 / 1.54 (mean reduction 0.68).
  auto final_max_strain = [](Category c, uint64_t seed, double strain_limit) {
    VolunteerOptions o;
    o.task = Task::kFolding;
    o.garment.category = c;
    o.garment.seed = seed;
    o.garment.target_vertices = 900;
    o.sim = DefaultClothSimOptions(c);
    o.sim.strain_limit = strain_limit;
    StatusOr<EpisodeResult> r = RunEpisode(o);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->stats.max_strain : 0.0;
  };
  double gain = 0;
  for (Category c : {Category::kSkirt, Category::kTop}) {
    for (uint64_t seed = 0; seed < 3; ++seed) {
      SCOPED_TRACE(std::string(CategoryName(c)) + " seed " + std::to_string(seed));
      const double limited = final_max_strain(c, seed, 1.1),
                   unlimited = final_max_strain(c, seed, 0);
      EXPECT_LT(limited, 2.0);
      EXPECT_GT(unlimited, limited);
      gain += (unlimited - limited) / 6;
    }
  }
  EXPECT_GT(gain, 0.5) << "mean reduction of the final max strain";
}

}  // namespace vrg
