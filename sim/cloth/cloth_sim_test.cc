#include "sim/cloth/cloth_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/cloth/coverage.h"
#include "sim/cloth/hand_model.h"
#include "sim/cloth/scenarios.h"
#include "sim/garment/garment_generator.h"
#include "sim/model/self_intersection.h"

namespace vrg {
namespace {

SimModel SmallModel(Category c = Category::kSkirt, int vertices = 800) {
  GarmentOptions g;
  g.category = c;
  g.seed = 2;
  g.target_vertices = vertices;
  return *CompileSimModel(*MakeProceduralGarment(g), DefaultClothSimOptions(c));
}

std::array<HandInput, 2> NoHands() { return {}; }

// A right (or left) hand whose pinch point is at `pinch` with the given aperture.
HandInput HandAt(HandSide side, const Vec3d& pinch, double aperture, int64_t t_ns = 0) {
  Rigid3d wrist;
  wrist.translation = pinch - PinchPointInWrist();
  return MakeScriptedHand(side, wrist, aperture, t_ns);
}

// A scenario with the default 2,000-vertex Tshirt of seed 0.
ScenarioOptions TshirtScenario(Scenario scenario, double seconds) {
  ScenarioOptions o;
  o.scenario = scenario;
  o.garment.category = Category::kTshirt;
  o.sim = DefaultClothSimOptions(Category::kTshirt);
  o.seconds = seconds;
  return o;
}

void Simulate(const SimModel& m, ClothState* s, double seconds,
              const std::array<HandInput, 2>& hands) {
  const int n = static_cast<int>(std::lround(seconds / m.options.substep_s));
  for (int i = 0; i < n; ++i) ASSERT_TRUE(Step(m, hands, s).ok());
}

// The top-layer node nearest the garment's centre (flat, front up).
int32_t CentreTopNode(const SimModel& m, const ClothState& s) {
  Box3d b;
  for (const Vec3d& p : s.positions()) b.Extend(p);
  int32_t best = -1;
  double best_d = INFINITY;
  for (size_t i = 0; i < s.positions().size(); ++i) {
    if (m.garment.vertex_panel[i] != Panel::kFront) continue;
    const Vec3d& p = s.positions()[i];
    const double d = std::hypot(p.x - b.Center().x, p.z - b.Center().z);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int32_t>(i);
    }
  }
  return best;
}

TEST(HandModelTest, TipsAreApartByTheAperture) {
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    const HandInput h = HandAt(side, {0.1, 1.0, 0.2}, 0.05);
    EXPECT_NEAR(Norm(h.JointPosition(kThumbTip) - h.JointPosition(kIndexTip)), 0.05, 1e-12);
    const Vec3d mid = (h.JointPosition(kThumbTip) + h.JointPosition(kIndexTip)) * 0.5;
    EXPECT_NEAR(Norm(mid - Vec3d(0.1, 1.0, 0.2)), 0, 1e-12);
    for (const HandJointPose& j : h.joints) EXPECT_TRUE(j.position_valid);
    // The palm sits above the pinch point (it must not reach the cloth first).
    EXPECT_GT(h.JointPosition(kPalm).y - 0.03, mid.y);
  }
}

TEST(ClothSimTest, OptionsCheckNamesTheField) {
  ClothSimOptions o;
  o.substep_s = 0.1;
  EXPECT_NE(o.Check().message().find("ClothSimOptions.substep_s"), std::string::npos);
  o = ClothSimOptions();
  o.pinch_open_m = o.pinch_close_m;
  EXPECT_NE(o.Check().message().find("ClothSimOptions.pinch_open_m"), std::string::npos);
  o = ClothSimOptions();
  o.max_grasp_nodes = 9;
  EXPECT_NE(o.Check().message().find("max_grasp_nodes"), std::string::npos);
}

TEST(ClothSimTest, DropSettlesOnTheTable) {
  ScenarioOptions o = TshirtScenario(Scenario::kDrop, 3);
  auto r = RunScenario(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->stats.nan_detected);
  EXPECT_EQ(r->warnings.nan_nodes, 0);
  EXPECT_EQ(r->stats.below_table_nodes, 0);
  EXPECT_GE(r->stats.min_height_above_table_m, -0.002);
  // Lying flat: everything within a few layer thicknesses of the table.
  EXPECT_LT(r->stats.max_height_above_table_m, 0.05);
  EXPECT_LT(r->settled_speed_mps, 0.01) << "95 % of nodes still moving";
  EXPECT_LT(r->stats.max_strain, 1.3);
  EXPECT_EQ(r->stats.self_overlap_pairs, 0);
}

TEST(ClothSimTest, PileStacksLayersInsteadOfInterpenetrating) {
  // 7 s: a heap can still be sliding apart at 5 s (seed 0 is at 0.034 m/s then, 0.005 at 7 s).
  ScenarioOptions o = TshirtScenario(Scenario::kPile, 7);
  auto with = RunScenario(o);
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  o.sim.self_collision = false;
  auto without = RunScenario(o);
  ASSERT_TRUE(without.ok());
  // Bound: at most 0.25 % of the vertices in pairs closer than the thickness (a handful).
  const int64_t bound = with->vertices / 400;
  EXPECT_LE(with->stats.self_overlap_pairs, bound);
  EXPECT_GT(without->stats.self_overlap_pairs, 5 * std::max<int64_t>(bound, 1))
      << "without the pass the heap interpenetrates, so the test can fail";
  EXPECT_EQ(with->stats.below_table_nodes, 0);
  EXPECT_FALSE(with->stats.nan_detected);
  EXPECT_LT(with->settled_speed_mps, 0.03);
}

TEST(ClothSimTest, ContinuousCollisionsCullNothingThatCollidesInACollapsingHeap) {
  // A Tshirt hanging upright collapses into a heap: crumpled layers, folds, fans around crumpled
  // vertices. Every substep also detects with no pair culled: the normal-cone culling skipped
  // nothing that collides, and did skip patches.
  ClothSimOptions o = DefaultClothSimOptions(Category::kTshirt);
  o.self_collision_ccd = true;
  GarmentOptions g;
  g.category = Category::kTshirt;
  g.seed = 3;
  g.target_vertices = 800;
  const SimModel m = *CompileSimModel(*MakeProceduralGarment(g), o);
  auto s = std::move(ClothState::Create(m, HangingUpright(m, 0.05)).value());
  s->CheckCulling(true);
  int64_t safe = 0, collisions = 0;
  for (int k = 0; k < 480; ++k) {
    ASSERT_TRUE(Step(m, NoHands(), s.get()).ok());
    safe += s->last_ccd().safe_patches;
    collisions += s->last_ccd().collisions;
  }
  EXPECT_EQ(s->culling_misses(), 0);
  EXPECT_GT(safe, 480) << "the culling skipped patches";
  EXPECT_GT(collisions, 0) << "the layers did collide";
  EXPECT_EQ(s->warnings().unresolved_collisions, 0);
  EXPECT_EQ(SelfIntersectionCounter(m.garment.faces).Count(s->positions()).intersecting_edges, 0);
}

TEST(ClothSimTest, PinchGraspsLiftsAndReleases) {
  const SimModel m = SmallModel();
  auto s = std::move(ClothState::Create(m, FlatOnTable(m, 0.002)).value());
  Simulate(m, s.get(), 0.2, NoHands());
  const int32_t target = CentreTopNode(m, *s);
  const Vec3d surface = s->positions()[target] + Vec3d(0, 0.006, 0);

  // A pinch 30 cm above the cloth grasps nothing.
  std::array<HandInput, 2> hands{};
  hands[1] = HandAt(HandSide::kRight, surface + Vec3d(0, 0.3, 0), 0.07);
  Simulate(m, s.get(), 0.05, hands);
  hands[1] = HandAt(HandSide::kRight, surface + Vec3d(0, 0.3, 0), 0.01);
  Simulate(m, s.get(), 0.3, hands);
  EXPECT_EQ(s->GripVertexIds(HandSide::kRight), std::vector<int32_t>{-1});
  EXPECT_TRUE(s->events().empty());

  // Open hand onto the cloth, then pinch: the touched patch is grasped.
  hands[1] = HandAt(HandSide::kRight, surface, 0.07);
  Simulate(m, s.get(), 0.1, hands);
  EXPECT_EQ(s->GripVertexIds(HandSide::kRight), std::vector<int32_t>{-1})
      << "open hand holds nothing";
  hands[1] = HandAt(HandSide::kRight, surface, 0.01);
  Simulate(m, s.get(), 0.05, hands);
  const std::vector<int32_t> ids = s->GripVertexIds(HandSide::kRight);
  ASSERT_NE(ids[0], -1);
  EXPECT_LE(ids.size(), 8u);
  ASSERT_EQ(s->events().size(), 1u);
  EXPECT_EQ(s->events()[0].type, SimEventType::kGrasp);
  EXPECT_EQ(s->events()[0].vertex, ids[0]);
  for (int32_t i : ids) {
    EXPECT_LT(Norm(s->positions()[i] - surface), m.options.grasp_radius_m + 0.01) << "vertex " << i;
  }
  // Closest first.
  for (size_t k = 1; k < ids.size(); ++k) {
    EXPECT_LE(Norm(s->positions()[ids[k - 1]] - surface),
              Norm(s->positions()[ids[k]] - surface) + 1e-9);
  }

  // Raising the hand lifts the garment; held nodes follow the hand rigidly.
  const Vec3d before = s->positions()[ids[0]];
  for (int k = 1; k <= 60; ++k) {
    hands[1] = HandAt(HandSide::kRight, surface + Vec3d(0, 0.3 * k / 60.0, 0), 0.01);
    ASSERT_TRUE(Step(m, hands, s.get()).ok());
  }
  Simulate(m, s.get(), 0.5, hands);
  EXPECT_NEAR(s->positions()[ids[0]].y - before.y, 0.3, 0.002);
  double top = -INFINITY, bottom = INFINITY;
  for (const Vec3d& p : s->positions()) {
    top = std::max(top, p.y);
    bottom = std::min(bottom, p.y);
  }
  EXPECT_GT(top - m.options.table_top_m, 0.28);
  EXPECT_EQ(s->GripVertexIds(HandSide::kRight), ids) << "ids stay while holding";

  // The other hand cannot steal held nodes.
  hands[0] = HandAt(HandSide::kLeft, s->positions()[ids[0]], 0.07);
  Simulate(m, s.get(), 0.05, hands);
  hands[0] = HandAt(HandSide::kLeft, s->positions()[ids[0]], 0.01);
  Simulate(m, s.get(), 0.05, hands);
  for (int32_t i : s->GripVertexIds(HandSide::kLeft)) {
    EXPECT_EQ(std::count(ids.begin(), ids.end(), i), 0) << "vertex " << i << " held twice";
  }
  hands[0] = HandInput();  // the left hand leaves (and drops whatever it took)

  // Opening releases the patch; it falls back towards the table. How far it falls in 1 s depends on
  // how the garment lands (a Skirt can land as a tent that settles slowly: 0.05-0.19 m above the
  // table over garment seeds 0-5, with Bullet's link solve and ours alike), but a held vertex would
  // stay 0.3 m up.
  s->ClearEvents();
  hands[1] = HandAt(HandSide::kRight, surface + Vec3d(0, 0.3, 0), 0.07);
  Simulate(m, s.get(), 1.0, hands);
  EXPECT_EQ(s->GripVertexIds(HandSide::kRight), std::vector<int32_t>{-1});
  ASSERT_FALSE(s->events().empty());
  EXPECT_EQ(s->events().back().type, SimEventType::kRelease);
  EXPECT_LT(s->positions()[ids[0]].y - m.options.table_top_m, 0.2);
  EXPECT_FALSE(ComputeClothStats(m, *s).nan_detected);
}

TEST(ClothSimTest, AerodynamicDragSlowsAFlatGarmentFallingThroughTheAir) {
  // A Skirt falling flat 1 m above the table for 0.3 s. Mean fall speed: 2.08 m/s without drag
  // (kDP damping already holds it well below free fall, 2.94 m/s), 2.08 at the default drag 0.01,
  // 2.02 at 0.3, 1.88 at 1.0: Bullet's aerodynamics act, but at the default values they are small
  // next to kDP damping (docs/SIMULATION.md).
  auto mean_fall_speed = [](double drag, double lift) {
    GarmentOptions g;
    g.category = Category::kSkirt;
    g.seed = 2;
    g.target_vertices = 800;
    ClothSimOptions o = DefaultClothSimOptions(g.category);
    o.drag = drag;
    o.lift = lift;
    const SimModel m = *CompileSimModel(*MakeProceduralGarment(g), o);
    auto s = std::move(ClothState::Create(m, FlatOnTable(m, 1.0)).value());
    Simulate(m, s.get(), 0.3, NoHands());
    double vy = 0;
    for (const Vec3d& v : s->velocities()) vy += v.y;
    return -vy / s->velocities().size();
  };
  const double still_air = mean_fall_speed(0, 0);
  EXPECT_GT(still_air, 1.5) << "falling";
  EXPECT_LT(still_air, 9.81 * 0.3) << "damped below free fall";
  const double some = mean_fall_speed(0.3, 0.05), more = mean_fall_speed(1.0, 0.05);
  EXPECT_LT(some, still_air - 0.03);
  EXPECT_LT(more, some - 0.05);
}

TEST(ClothSimTest, AFlingLaysTheGarmentDownAndLetsGo) {
  // Where a fling leaves the garment is chaotic: coverage 0.45-0.65 over garment seeds 0-5
  // (0.49-0.54 with Bullet's own link solve). Seeds 1 and 2 must be laid out too.
  for (uint32_t seed : {1u, 2u}) {
    ScenarioOptions o = TshirtScenario(Scenario::kFling, 5);
    o.garment.seed = seed;
    auto r = RunScenario(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_GT(r->coverage, 0.4) << "seed " << seed;
    EXPECT_EQ(r->events.size(), 2u) << "seed " << seed;
  }
  auto with = RunScenario(TshirtScenario(Scenario::kFling, 5));
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  EXPECT_GT(with->coverage, 0.4);
  EXPECT_EQ(with->stats.below_table_nodes, 0);
  EXPECT_LT(with->settled_speed_mps, 0.05);
  // Laid down on the table, not hanging over its edge (a garment that does slides off slowly).
  const ClothSimOptions o = DefaultClothSimOptions(Category::kTshirt);
  for (const Vec3d& p : with->final_positions) {
    ASSERT_LT(std::abs(p.x), o.table_size_x_m / 2);
    ASSERT_LT(std::abs(p.z), o.table_size_z_m / 2);
  }
  ASSERT_EQ(with->events.size(), 2u);
  EXPECT_EQ(with->events[0].type, SimEventType::kGrasp);
  EXPECT_EQ(with->events[1].type, SimEventType::kRelease);
}

TEST(ClothSimOptionsTest, SetByNameChecksNameValueAndRange) {
  ClothSimOptions o;
  ASSERT_TRUE(SetClothSimOption("friction=0.9", &o).ok());
  EXPECT_EQ(o.friction, 0.9);
  ASSERT_TRUE(SetClothSimOption("position_iterations=12", &o).ok());
  EXPECT_EQ(o.position_iterations, 12);
  ASSERT_TRUE(SetClothSimOption("self_collision=false", &o).ok());
  EXPECT_FALSE(o.self_collision);
  ASSERT_TRUE(SetClothSimOption("self_collision=1", &o).ok());
  EXPECT_TRUE(o.self_collision);
  for (auto member : {&ClothSimOptions::batched_links, &ClothSimOptions::own_table_contacts,
                      &ClothSimOptions::exact_table_contacts}) {
    const std::string flag = member == &ClothSimOptions::batched_links ? "batched_links"
                             : member == &ClothSimOptions::own_table_contacts
                                 ? "own_table_contacts"
                                 : "exact_table_contacts";
    SCOPED_TRACE(flag);
    ClothSimOptions b;
    ASSERT_TRUE(SetClothSimOption(flag + "=true", &b).ok());
    EXPECT_TRUE(b.*member);
    ASSERT_TRUE(SetClothSimOption(flag + "=0", &b).ok());
    EXPECT_FALSE(b.*member);
  }
  // Exact contacts are a kind of our own contacts.
  ClothSimOptions mixed;
  mixed.own_table_contacts = false;
  mixed.exact_table_contacts = true;
  EXPECT_NE(mixed.Check().message().find("exact_table_contacts"), std::string::npos);
  ClothSimOptions exact;
  ASSERT_TRUE(SetClothSimOption("exact_table_contacts=true", &exact).ok());
  const Status s = SetClothSimOption("own_table_contacts=false", &exact);
  EXPECT_NE(s.message().find("exact_table_contacts"), std::string::npos) << s.ToString();
  EXPECT_TRUE(exact.own_table_contacts) << "unchanged on error";
  ASSERT_TRUE(SetClothSimOption("strain_limit=0", &o).ok());
  EXPECT_EQ(o.strain_limit, 0);
  const ClothSimOptions before = o;
  struct Bad {
    const char* assignment;
    const char* message;
  };
  for (const Bad& b :
       {Bad{"frictio=1", "unknown sim option 'frictio'"}, Bad{"friction", "expected NAME=VALUE"},
        Bad{"friction=", "expected NAME=VALUE"}, Bad{"friction=abc", "not a number"},
        Bad{"friction=9", "ClothSimOptions.friction"},
        Bad{"position_iterations=2.5", "must be an integer"},
        Bad{"strain_limit=0.9", "ClothSimOptions.strain_limit"}}) {
    const Status st = SetClothSimOption(b.assignment, &o);
    ASSERT_FALSE(st.ok()) << b.assignment;
    EXPECT_NE(st.message().find(b.message), std::string::npos) << st.message();
  }
  for (const ClothSimDoubleField& f : ClothSimDoubleFields()) {
    EXPECT_EQ(o.*(f.member), before.*(f.member)) << f.name << " unchanged on error";
  }
  EXPECT_EQ(o.position_iterations, before.position_iterations);
}

TEST(ClothSimTest, APinchTurnsWithTheClothLikeAHinge) {
  // One hand folds a flat Skirt in half by the middle of its +z edge: pinch, half a turn about the
  // crease (z = centre) to the mirror point, let go. The thumb-index axis is the world x axis,
  // parallel to the crease. A hinged patch turns over with the layer (about -pi about +x, as the
  // edge goes up and over towards -z); a rigid one keeps its orientation and lands upside down
  // against the layer around it, whose links then stay stretched.
  auto fold = [](bool hinge, double* turn_rad, double* max_strain, int* unturned) {
    SimModel m = SmallModel();
    m.options.grasp_hinge = hinge;
    auto s = std::move(ClothState::Create(m, FlatOnTable(m, 0.002)).value());
    Simulate(m, s.get(), 0.3, NoHands());
    Box3d b;
    for (const Vec3d& p : s->positions()) b.Extend(p);
    int32_t edge = -1;  // the top-layer node nearest the middle of the +z edge, 3 cm in
    double best = INFINITY;
    for (size_t i = 0; i < s->positions().size(); ++i) {
      if (m.garment.vertex_panel[i] != Panel::kFront) continue;
      const Vec3d& p = s->positions()[i];
      const double d = std::hypot(p.x - b.Center().x, p.z - (b.max.z - 0.03));
      if (d < best) {
        best = d;
        edge = static_cast<int32_t>(i);
      }
    }
    const std::vector<Vec3d> flat = s->positions();
    const Vec3d start = flat[edge] + Vec3d(0, 0.006, 0);
    const double zc = b.Center().z, r = start.z - zc;
    std::array<HandInput, 2> hands{};
    hands[1] = HandAt(HandSide::kRight, start, 0.07);
    Simulate(m, s.get(), 0.05, hands);
    hands[1] = HandAt(HandSide::kRight, start, 0.01);
    Simulate(m, s.get(), 0.1, hands);
    EXPECT_GT(s->grasp(HandSide::kRight).count, 0);
    const int n = 360;  // 1.5 s
    Vec3d p = start;
    for (int k = 1; k <= n; ++k) {
      const double th = M_PI * k / n;
      p = Vec3d(start.x, start.y + 0.8 * r * std::sin(th) + 0.01 * k / n, zc + r * std::cos(th));
      hands[1] = HandAt(HandSide::kRight, p, 0.01);
      Simulate(m, s.get(), m.options.substep_s, hands);
    }
    *turn_rad = s->grasp(HandSide::kRight).hinge_angle_rad;
    hands[1] = HandAt(HandSide::kRight, p, 0.07);  // let go
    Simulate(m, s.get(), 0.05, hands);
    EXPECT_EQ(s->grasp(HandSide::kRight).count, 0);
    Simulate(m, s.get(), 0.8, NoHands());
    *max_strain = ComputeClothStats(m, *s).max_strain;
    // Front triangles of the folded half (away from the crease) face down now, as their layer
    // does; those that still face up were carried upside down against it.
    *unturned = 0;
    auto normal_y = [&](const std::vector<Vec3d>& x, const std::array<int32_t, 3>& f) {
      return Cross(x[f[1]] - x[f[0]], x[f[2]] - x[f[0]]).y;
    };
    for (const auto& f : m.garment.faces) {
      bool folded = true;
      for (const int32_t i : f) {
        folded &= m.garment.vertex_panel[i] == Panel::kFront && flat[i].z > zc + 0.05;
      }
      if (folded && normal_y(flat, f) * normal_y(s->positions(), f) > 0) ++*unturned;
    }
  };
  double turn_hinge, turn_rigid, strain_hinge, strain_rigid;
  int unturned_hinge, unturned_rigid;
  fold(true, &turn_hinge, &strain_hinge, &unturned_hinge);
  fold(false, &turn_rigid, &strain_rigid, &unturned_rigid);
  EXPECT_NEAR(turn_hinge, -M_PI, 0.5) << "turned over with the layer";
  EXPECT_EQ(turn_rigid, 0.0);
  // Measured: 0 of the folded half's front triangles unturned with the hinge, 50 without.
  EXPECT_LE(unturned_hinge, 2);
  EXPECT_GT(unturned_rigid, 10) << "the test would not see a rigid patch";
  EXPECT_LT(strain_hinge, strain_rigid);  // 1.18 and 1.46
}

TEST(CoverageTest, ProjectedAreaOfKnownShapes) {
  // A 0.5 m x 0.4 m rectangle in the x-z plane, plus a copy 1 cm above (counted once).
  std::vector<Vec3d> x = {{0, 0, 0},    {0.5, 0, 0},    {0.5, 0, 0.4},    {0, 0, 0.4},
                          {0, 0.01, 0}, {0.5, 0.01, 0}, {0.5, 0.01, 0.4}, {0, 0.01, 0.4}};
  std::vector<std::array<int32_t, 3>> f = {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}, {4, 7, 6}};
  EXPECT_NEAR(ProjectedAreaXZ(x, f, 0.005), 0.2, 0.2 * 0.03);
  // Standing vertically (in the x-y plane) it covers almost nothing.
  std::vector<Vec3d> wall = {{0, 0, 0}, {0.5, 0, 0}, {0.5, 0.4, 0}, {0, 0.4, 0}};
  EXPECT_LT(ProjectedAreaXZ(wall, {{0, 1, 2}, {0, 2, 3}}, 0.005), 0.01);
}

TEST(ClothSimTest, OverstretchGuardHoldsTwoHandsBack) {
  const SimModel m = SmallModel();
  auto s = std::move(ClothState::Create(m, FlatOnTable(m, 0.002)).value());
  Simulate(m, s.get(), 0.1, NoHands());
  // Grasp two nodes 10 cm apart along x, then pull the hands 40 cm further apart.
  const int32_t centre = CentreTopNode(m, *s);
  const Vec3d c = s->positions()[centre] + Vec3d(0, 0.006, 0);
  const Vec3d dl(-0.05, 0, 0), dr(0.05, 0, 0);
  std::array<HandInput, 2> hands{};
  hands[0] = HandAt(HandSide::kLeft, c + dl, 0.07);
  hands[1] = HandAt(HandSide::kRight, c + dr, 0.07);
  Simulate(m, s.get(), 0.05, hands);
  hands[0] = HandAt(HandSide::kLeft, c + dl, 0.01);
  hands[1] = HandAt(HandSide::kRight, c + dr, 0.01);
  Simulate(m, s.get(), 0.05, hands);
  ASSERT_NE(s->GripVertexIds(HandSide::kLeft)[0], -1);
  ASSERT_NE(s->GripVertexIds(HandSide::kRight)[0], -1);
  for (int k = 1; k <= 120; ++k) {
    const Vec3d spread(0.2 * k / 120.0, 0.1 * k / 120.0, 0);
    hands[0] = HandAt(HandSide::kLeft, c + dl - Vec3d(spread.x, -spread.y, 0), 0.01);
    hands[1] = HandAt(HandSide::kRight, c + dr + spread, 0.01);
    ASSERT_TRUE(Step(m, hands, s.get()).ok());
  }
  EXPECT_GT(s->warnings().overstretch_substeps, 0);
  const Vec3d l = s->positions()[s->GripVertexIds(HandSide::kLeft)[0]];
  const Vec3d r = s->positions()[s->GripVertexIds(HandSide::kRight)[0]];
  const double rest = Norm(m.rest[s->GripVertexIds(HandSide::kLeft)[0]] -
                           m.rest[s->GripVertexIds(HandSide::kRight)[0]]);
  EXPECT_LT(Norm(r - l), 1.35 * rest) << "the cloth was not torn apart";
  EXPECT_LT(ComputeClothStats(m, *s).max_strain, 2.0);
}

TEST(ClothSimTest, SameInputsGiveBitIdenticalStates) {
  ScenarioOptions o;
  o.scenario = Scenario::kLift;
  o.garment.category = Category::kTop;
  o.garment.target_vertices = 800;
  o.sim = DefaultClothSimOptions(Category::kTop);
  o.seconds = 1.2;
  auto a = RunScenario(o);
  auto b = RunScenario(o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->final_positions.size(), b->final_positions.size());
  EXPECT_TRUE(a->final_positions == b->final_positions);
  EXPECT_FALSE(a->events.empty()) << "the run exercised grasping";
}

TEST(ClothSimTest, BrokenHandInputIsIgnored) {
  const SimModel m = SmallModel();
  auto s = std::move(ClothState::Create(m, FlatOnTable(m, 0.002)).value());
  std::array<HandInput, 2> hands{};
  hands[1] = HandAt(HandSide::kRight, {NAN, 1, 0}, 0.01);
  Simulate(m, s.get(), 0.1, hands);
  hands[1].joints[kIndexTip].position_valid = false;
  Simulate(m, s.get(), 0.1, hands);
  EXPECT_FALSE(ComputeClothStats(m, *s).nan_detected);
  EXPECT_EQ(s->GripVertexIds(HandSide::kRight), std::vector<int32_t>{-1});
}

TEST(SelfCollisionTest, PushesANonNeighbourVertexToTheThickness) {
  // Two triangles far apart at rest, brought 3 mm apart.
  const std::vector<Vec3d> rest = {{0, 0, 0},     {1, 0, 0}, {0, 0, 1},
                                   {0.2, 1, 0.2}, {2, 1, 2}, {2, 1, 3}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> x = rest, v(rest.size(), Vec3d(0, 0, 0));
  x[3] = {0.2, 0.003, 0.2};
  v[3] = {0, -1, 0};
  std::vector<double> im(rest.size(), 1.0);
  SelfCollision sc(rest, faces, side, 0.5, 0.008, 0.004);
  const SelfCollisionStats st = sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data());
  EXPECT_GE(st.corrections, 1);
  // Distance from vertex 3 to triangle 0 is now the thickness, and it no longer approaches.
  // The closest point has barycentrics (0.6, 0.2, 0.2); the pass moved both sides along y.
  const double q = 0.6 * x[0].y + 0.2 * x[1].y + 0.2 * x[2].y;
  EXPECT_NEAR(x[3].y - q, 0.008, 1e-9);
  const double vq = 0.6 * v[0].y + 0.2 * v[1].y + 0.2 * v[2].y;
  EXPECT_GE(v[3].y - vq, -1e-12);
  EXPECT_LT(x[0].y, 0.0) << "the triangle moved too (equal inverse masses)";
}

TEST(SelfCollisionTest, AVertexThatCrossedSinceTheStartGoesBackToItsSide) {
  // Vertex 3 started 3 mm above triangle 0 and is now 2 mm below it. Without the start it is
  // pushed further down, to the thickness below; with it, back up to the thickness above.
  const std::vector<Vec3d> rest = {{0, 0, 0},     {1, 0, 0}, {0, 0, 1},
                                   {0.2, 1, 0.2}, {2, 1, 2}, {2, 1, 3}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> start = rest;
  start[3] = {0.2, 0.003, 0.2};
  std::vector<double> im(rest.size(), 1.0);
  const auto height_after = [&](const Vec3d* x_start) {
    std::vector<Vec3d> x = start, v(rest.size(), Vec3d(0, 0, 0));
    x[3].y = -0.002;
    SelfCollision sc(rest, faces, side, 0.5, 0.008, 0.004);
    EXPECT_GE(sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data(), x_start).corrections, 1);
    return x[3].y - (0.6 * x[0].y + 0.2 * x[1].y + 0.2 * x[2].y);  // above the closest point
  };
  EXPECT_NEAR(height_after(nullptr), -0.008, 1e-9);
  EXPECT_NEAR(height_after(start.data()), 0.008, 1e-9);
}

TEST(SelfCollisionTest, NoVertexMovesFurtherThanTheOverlap) {
  // A held vertex (inverse mass 0) 3 mm above a triangle whose only free vertex has barycentric
  // weight 0.05 at the closest point: exact inverse-mass splitting would move that vertex
  // (8 - 3) mm / 0.05 = 10 cm. Seen as a 28 cm jump of one node as a hand grasped a folded stack.
  const std::vector<Vec3d> rest = {{0, 0, 0},      {1, 0, 0}, {0, 0, 1},
                                   {0.45, 1, 0.5}, {2, 1, 2}, {2, 1, 3}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> x = rest, v(rest.size(), Vec3d(0, 0, 0));
  x[3] = {0.45, 0.003, 0.5};  // barycentrics (0.05, 0.45, 0.5)
  v[3] = {0, -1, 0};
  std::vector<double> im(rest.size(), 0.0);
  im[0] = 1.0;  // the only free vertex of triangle 0
  SelfCollision sc(rest, faces, side, 0.5, 0.008, 0.004);
  const SelfCollisionStats st = sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data());
  EXPECT_GE(st.corrections, 1);
  EXPECT_LT(x[0].y, 0.0) << "the free vertex gave way";
  EXPECT_LE(Norm(x[0] - rest[0]), 0.005 + 1e-12) << "at most the 5 mm overlap";
  EXPECT_LE(Norm(v[0]), 1.0 + 1e-12) << "nor faster than the approach";
  EXPECT_EQ(x[3].y, 0.003) << "the held vertex stays";
}

TEST(SelfCollisionTest, RestNeighboursAreLeftAlone) {
  // Vertex 3 sits 3 mm above triangle 0 in the rest pose already: a neighbour, never pushed.
  const std::vector<Vec3d> rest = {{0, 0, 0},         {1, 0, 0}, {0, 0, 1},
                                   {0.2, 0.003, 0.2}, {2, 1, 2}, {2, 1, 3}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> x = rest, v(rest.size(), Vec3d(0, 0, 0));
  std::vector<double> im(rest.size(), 1.0);
  SelfCollision sc(rest, faces, side, 0.5, 0.008, 0.004);
  EXPECT_EQ(sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data()).corrections, 0);
  EXPECT_EQ(x, rest);
}

// Vertex 3 starts 20 mm above triangle 0 (outside thickness + skin = 12 mm) and sinks `step_m` per
// pass for `passes` passes (then rests on it, pushed back to the thickness); returns the number of
// list rebuilds and whether any pass was in fast-motion mode. The vertex must be stopped at the
// thickness in every pass.
struct Approach {
  int rebuilds = 0;
  bool fast_motion = false;
  int64_t listed_after_rest = 0;
  bool rebuilt_after_rest = true;
};
Approach SinkOntoATriangle(double step_m, int passes) {
  const std::vector<Vec3d> rest = {{0, 0, 0},     {1, 0, 0}, {0, 0, 1},
                                   {0.2, 1, 0.2}, {2, 1, 2}, {2, 1, 3}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> x = rest, v(rest.size(), Vec3d(0, 0, 0));
  x[3] = {0.2, 0.020, 0.2};
  x[4] = {2, 0.020, 2};
  x[5] = {2, 0.020, 3};
  std::vector<double> im(rest.size(), 1.0);
  im[0] = im[1] = im[2] = 0;  // the triangle stays put
  SelfCollision sc(rest, faces, side, 0.5, 0.008, 0.004);
  Approach r;
  for (int pass = 0; pass < passes; ++pass) {
    const SelfCollisionStats st = sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data());
    r.rebuilds += st.rebuilt;
    r.fast_motion |= st.fast_motion;
    EXPECT_GE(x[3].y, 0.008 - 1e-9) << "pass " << pass;
    x[3].y -= step_m;
  }
  // Then at rest for long enough to leave fast-motion mode and reuse the list.
  x[3].y += step_m;
  SelfCollisionStats st;
  for (int pass = 0; pass < 20; ++pass) {
    st = sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data());
  }
  r.rebuilt_after_rest = st.rebuilt;
  r.listed_after_rest = st.listed_pairs;
  EXPECT_FALSE(st.fast_motion);
  return r;
}

TEST(SelfCollisionTest, AReusedCandidateListStillCatchesASlowApproach) {
  // 0.1 mm per pass: the list lasts ~20 passes (half the 4 mm skin), so it is reused.
  const Approach slow = SinkOntoATriangle(0.0001, 200);
  EXPECT_GE(slow.rebuilds, 2);
  EXPECT_LE(slow.rebuilds, 12) << "the list should be reused between rebuilds";
  EXPECT_FALSE(slow.fast_motion);
  EXPECT_FALSE(slow.rebuilt_after_rest) << "nothing moved";
  EXPECT_GE(slow.listed_after_rest, 1);
}

TEST(SelfCollisionTest, FastMotionRebuildsWithoutASkinEveryPassAndStillCatches) {
  // 1 mm per pass: a list with the skin would last 2 passes, so it is rebuilt every pass until the
  // vertex lands (after 12 passes) and a probe sees it at rest.
  const Approach fast = SinkOntoATriangle(0.001, 40);
  EXPECT_TRUE(fast.fast_motion);
  EXPECT_GE(fast.rebuilds, 10);
  EXPECT_FALSE(fast.rebuilt_after_rest);
}

// The 2,000-vertex Tshirt's model and its positions after a 1 s heap (the pile scenario); no
// positions if the scenario failed.
struct Heap {
  SimModel model;
  std::vector<Vec3d> positions;
};
Heap TshirtHeap() {
  StatusOr<ScenarioResult> heap = RunScenario(TshirtScenario(Scenario::kPile, 1.0));
  EXPECT_TRUE(heap.ok()) << heap.status().ToString();
  GarmentOptions g;
  g.category = Category::kTshirt;
  return {*CompileSimModel(*MakeProceduralGarment(g), DefaultClothSimOptions(Category::kTshirt)),
          heap.ok() ? heap->final_positions : std::vector<Vec3d>()};
}

TEST(SelfCollisionTest, TheAvx2ListBuildGivesTheSameCandidatesAndCorrectionsAsTheScalarOne) {
  // A 1 s heap of the 2,000-vertex Tshirt: one pass with a list built without a skin, then 30
  // passes with the skin, the heap jittered between them so that the list is built again along
  // the way. Positions, velocities and counts must be bit-identical whatever the CPU offers.
  const Heap heap = TshirtHeap();
  ASSERT_FALSE(heap.positions.empty());
  const SimModel& m = heap.model;
  const ClothSimOptions& o = m.options;
  const std::vector<double> im(m.rest.size(), 1.0);
  struct Run {
    std::vector<Vec3d> x, v;
    int64_t listed = 0, corrections = 0;
  };
  // Also without panel labels (as an imported mesh), where only the rest distance and the
  // triangles around a vertex filter the list.
  const std::vector<uint8_t> unlabelled(m.rest.size(), SelfCollision::kSideUnknown);
  auto run = [&](SelfCollision::Scan scan, const std::vector<uint8_t>& sides, double skin, Run* r) {
    SelfCollision sc(m.rest, m.garment.faces, sides, m.mean_edge_m, o.self_collision_thickness_m,
                     skin);
    if (!sc.UseScan(scan)) return false;
    EXPECT_EQ(sc.scan(), scan);
    r->x = heap.positions;
    r->v.assign(m.rest.size(), Vec3d(0, 0.01, 0));
    for (int pass = 0; pass < (skin > 0 ? 30 : 1); ++pass) {
      const SelfCollisionStats st =
          sc.Resolve(o.self_collision_thickness_m, o.self_collision_rest_exclusion,
                     o.self_collision_friction, im.data(), r->x.data(), r->v.data());
      r->listed += st.listed_pairs;
      r->corrections += st.corrections;
      // Every vertex sinks 0.3 mm, every tenth also moves 3 mm sideways now and then.
      for (size_t i = 0; i < r->x.size(); ++i) {
        r->x[i].y -= 0.0003;
        if (i % 10 == static_cast<size_t>(pass % 10)) r->x[i].x += 0.003;
      }
    }
    return true;
  };
  for (const std::vector<uint8_t>* sides : {&m.vertex_side, &unlabelled}) {
    for (double skin : {0.0, o.self_collision_skin_m}) {
      const std::string what = std::string(sides == &unlabelled ? "unlabelled" : "labelled") +
                               ", skin " + std::to_string(skin);
      Run scalar;
      ASSERT_TRUE(run(SelfCollision::Scan::kScalar, *sides, skin, &scalar));
      EXPECT_GT(scalar.corrections, 100) << "a heap has many contacts; " << what;
      Run simd;
      if (!run(SelfCollision::Scan::kAvx2, *sides, skin, &simd)) GTEST_SKIP() << "no AVX2 here";
      EXPECT_EQ(simd.listed, scalar.listed) << what;
      EXPECT_EQ(simd.corrections, scalar.corrections) << what;
      EXPECT_TRUE(simd.x == scalar.x && simd.v == scalar.v) << what;
    }
  }
}

TEST(SelfCollisionTest, TheBatchedRejectsGiveTheSameCorrectionsAsOnePairAtATime) {
  // A 1 s heap of the 2,000-vertex Tshirt (~190 corrections per pass, measured: 5,600 in 30),
  // 30 passes with the list built without and with the skin and the heap pressed and shifted
  // between them: the batch must start again after every correction, or later pairs of the same
  // vertex would be tested on stale positions.
  const Heap heap = TshirtHeap();
  ASSERT_FALSE(heap.positions.empty());
  const SimModel& m = heap.model;
  const ClothSimOptions& o = m.options;
  std::vector<double> im(m.rest.size(), 1.0);
  for (size_t i = 0; i < im.size(); i += 7) im[i] = 0;  // some immovable, as grasped nodes are
  for (double skin : {0.0, o.self_collision_skin_m}) {
    std::vector<Vec3d> x[2], v[2];
    int64_t corrections[2] = {0, 0}, tested[2] = {0, 0};
    for (int batched = 0; batched < 2; ++batched) {
      SelfCollision sc(m.rest, m.garment.faces, m.vertex_side, m.mean_edge_m,
                       o.self_collision_thickness_m, skin);
      sc.BatchRejects(batched == 1);
      x[batched] = heap.positions;
      v[batched].assign(m.rest.size(), Vec3d(0, -0.05, 0));
      for (int pass = 0; pass < 30; ++pass) {
        const SelfCollisionStats st =
            sc.Resolve(o.self_collision_thickness_m, o.self_collision_rest_exclusion,
                       o.self_collision_friction, im.data(), x[batched].data(), v[batched].data());
        corrections[batched] += st.corrections;
        tested[batched] += st.candidate_pairs;
        for (size_t i = 0; i < x[batched].size(); ++i) {
          x[batched][i].y -= 0.0005;
          if (i % 10 == static_cast<size_t>(pass % 10)) x[batched][i].z += 0.002;
        }
      }
    }
    EXPECT_GT(corrections[0], 3000) << "a pressed heap has many contacts; skin " << skin;
    EXPECT_EQ(corrections[1], corrections[0]) << "skin " << skin;
    EXPECT_EQ(tested[1], tested[0]) << "skin " << skin;
    EXPECT_TRUE(x[1] == x[0] && v[1] == v[0]) << "skin " << skin;
  }
}

TEST(SelfCollisionTest, AHashThatOverflowsCountsItAndStaysDeterministic) {
  // Two 10 cm triangles 4 mm apart, hashed in 1.8 cm cells: each covers ~50-100 cells, more than
  // the 96 entries that two triangles get, as when cloth explodes. The pass must count what it
  // dropped and give the same result every time and with either scan; with cells of a sane size
  // (nothing dropped) it pushes the layers to the thickness.
  const std::vector<Vec3d> rest = {{0, 0, 0}, {0.1, 0, 0}, {0, 0, 0.1},
                                   {0, 1, 0}, {0.1, 1, 0}, {0, 1, 0.1}};
  const std::vector<std::array<int32_t, 3>> faces = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<uint8_t> side(rest.size(), SelfCollision::kSideUnknown);
  std::vector<Vec3d> start = rest;
  for (int i = 3; i < 6; ++i) start[i].y = 0.004;
  const std::vector<double> im(rest.size(), 1.0);
  auto run = [&](double mean_edge_m, SelfCollision::Scan scan, SelfCollisionStats* st) {
    SelfCollision sc(rest, faces, side, mean_edge_m, 0.008, 0.0);
    std::vector<Vec3d> x = start, v(rest.size(), Vec3d(0, 0, 0));
    if (!sc.UseScan(scan)) return std::vector<Vec3d>();
    *st = sc.Resolve(0.008, 1.0, 0.0, im.data(), x.data(), v.data());
    return x;
  };
  SelfCollisionStats st, again, simd;
  const std::vector<Vec3d> x = run(0.01, SelfCollision::Scan::kScalar, &st);
  EXPECT_GT(st.overflow, 0);
  for (const Vec3d& p : x) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
  EXPECT_EQ(run(0.01, SelfCollision::Scan::kScalar, &again), x);
  EXPECT_EQ(again.overflow, st.overflow);
  const std::vector<Vec3d> x_simd = run(0.01, SelfCollision::Scan::kAvx2, &simd);
  if (!x_simd.empty()) {
    EXPECT_EQ(x_simd, x);
    EXPECT_EQ(simd.overflow, st.overflow);
  }
  SelfCollisionStats sane;
  const std::vector<Vec3d> pushed = run(0.1, SelfCollision::Scan::kScalar, &sane);
  EXPECT_EQ(sane.overflow, 0);
  EXPECT_GT(sane.corrections, 0);
  EXPECT_GE(pushed[3].y - pushed[0].y, 0.008 - 1e-9);
}

TEST(SelfCollisionTest, ClosestPointBarycentrics) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Vec3d w = ClosestPointBarycentric({0.2, 0.2, 5}, a, b, c);
  EXPECT_NEAR(w.x, 0.6, 1e-12);
  EXPECT_NEAR(w.y, 0.2, 1e-12);
  w = ClosestPointBarycentric({-1, -1, 0}, a, b, c);
  EXPECT_EQ(w, Vec3d(1, 0, 0));
  w = ClosestPointBarycentric({2, 2, 0}, a, b, c);
  EXPECT_NEAR(w.y, 0.5, 1e-12);
  EXPECT_NEAR(w.z, 0.5, 1e-12);
}

}  // namespace
}  // namespace vrg
