#include "sim/garment/garment_generator.h"

#include <gtest/gtest.h>

#include "sim/garment/canonical_box.h"
#include "sim/garment/garment_gltf.h"
#include "sim/garment/mesh_topology.h"
#include "sim/model/self_intersection.h"

namespace vrg {

// Readable names for parameterised tests.
void PrintTo(Category c, std::ostream* os) { *os << CategoryName(c); }

namespace {

constexpr int kSeedsPerCategory = 60;

class GeneratorByCategory : public ::testing::TestWithParam<Category> {};

// The worn shape is three-dimensional (front and back at least 10 cm apart somewhere, the front
// layer in front of the back one) and close to isometric with the flat pattern.
void ExpectAWornShape(const GarmentAsset& g) {
  Box3d extent;
  for (const Vec3f& p : g.worn_positions) extent.Extend(ToDouble(p));
  EXPECT_GE(extent.Size().y, 0.10) << "front and back apart by a body";
  int64_t in_front = 0, front = 0;
  for (int64_t i = 0; i < g.vertex_count(); ++i) {
    if (g.vertex_panel[i] != Panel::kFront) continue;
    ++front;
    in_front += g.worn_positions[i].y < g.worn_positions[g.twin[i]].y;
  }
  EXPECT_GT(in_front, 0.99 * front) << "the front layer stays in front of its back twin";
  double max_stretch = 0, sum = 0;
  int64_t edges = 0;
  for (const auto& f : g.faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      const double ratio = Norm(ToDouble(g.worn_positions[a] - g.worn_positions[b])) /
                           Norm(ToDouble(g.rest_positions[a] - g.rest_positions[b]));
      max_stretch = std::max(max_stretch, ratio - 1);
      sum += std::abs(ratio - 1), ++edges;
    }
  }
  EXPECT_LT(max_stretch, 0.15) << "no edge much longer than in the pattern";
  EXPECT_LT(sum / edges, 0.01) << "mean edge-length change";
}

// Every property the generator promises, checked for many seeds of one category.
TEST_P(GeneratorByCategory, MeshLabelsAndNocsHoldForManySeeds) {
  const Category category = GetParam();
  const Box3d box = CanonicalBox(category);
  Box3d nocs_union;
  for (uint64_t seed = 0; seed < kSeedsPerCategory; ++seed) {
    SCOPED_TRACE(std::string(CategoryName(category)) + " seed " + std::to_string(seed));
    GarmentOptions options;
    options.category = category;
    options.seed = seed;
    auto made = MakeProceduralGarment(options);
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    const GarmentAsset& g = *made;
    const int64_t n = g.vertex_count();

    // Size: the default budget is 1,500-2,500 vertices, met within 5 %.
    EXPECT_GE(n, 1500);
    EXPECT_LE(n, 2500);
    EXPECT_NEAR(static_cast<double>(n), options.target_vertices, 0.05 * options.target_vertices);

    // Topology and quality.
    const MeshReport r = AnalyzeMesh(g.rest_positions, g.faces);
    EXPECT_TRUE(r.Manifold());
    EXPECT_EQ(r.nonmanifold_vertices, 0);
    EXPECT_TRUE(r.ConsistentlyOriented());
    EXPECT_EQ(r.unreferenced_vertices, 0);
    EXPECT_EQ(r.components, 1);
    EXPECT_EQ(r.boundary_loops, ExpectedBoundaryLoops(category));
    EXPECT_EQ(r.euler_characteristic, 2 - ExpectedBoundaryLoops(category)) << "sphere with holes";
    EXPECT_GE(r.min_angle_deg, 20.0) << "face " << r.min_angle_face;
    EXPECT_LE(r.max_angle_deg, 140.0);

    // Arrays and labels.
    ASSERT_EQ(static_cast<int64_t>(g.nocs.size()), n);
    ASSERT_EQ(static_cast<int64_t>(g.worn_positions.size()), n);
    EXPECT_EQ(g.nocs_shape(), NocsShape::kWorn);
    ASSERT_EQ(static_cast<int64_t>(g.vertex_panel.size()), n);
    ASSERT_EQ(static_cast<int64_t>(g.vertex_region.size()), n);
    ASSERT_EQ(static_cast<int64_t>(g.twin.size()), n);
    EXPECT_EQ(*g.seed, seed);
    int64_t front = 0, back = 0, seam = 0, left = 0, right = 0;
    double max_abs_y = 0;
    for (int64_t i = 0; i < n; ++i) {
      const Vec3f& p = g.rest_positions[i];
      const Vec3f& q = g.rest_positions[g.twin[i]];
      ASSERT_EQ(g.twin[g.twin[i]], i) << "twins pair up";
      EXPECT_EQ(p.x, q.x);
      EXPECT_EQ(p.z, q.z);
      switch (g.vertex_panel[i]) {
        case Panel::kFront:
          ++front;
          EXPECT_LT(p.y, 0.0f);
          EXPECT_EQ(g.vertex_panel[g.twin[i]], Panel::kBack);
          break;
        case Panel::kBack:
          ++back;
          EXPECT_GT(p.y, 0.0f);
          break;
        case Panel::kSeam:
          ++seam;
          EXPECT_EQ(p.y, 0.0f);
          EXPECT_EQ(g.twin[i], i);
          break;
        default:
          ADD_FAILURE() << "unexpected panel";
      }
      max_abs_y = std::max(max_abs_y, std::abs(static_cast<double>(p.y)));
      const Region region = g.vertex_region[i];
      if (region == Region::kLeftSleeve || region == Region::kLeftLeg) {
        EXPECT_GT(p.x, 0.0f);
        ++left;
      }
      if (region == Region::kRightSleeve || region == Region::kRightLeg) {
        EXPECT_LT(p.x, 0.0f);
        ++right;
      }
      // NOCS of the worn shape: inside the unit cube, and exactly the category-box formula.
      const Vec3f& w = g.worn_positions[i];
      EXPECT_TRUE(box.Contains(ToDouble(w))) << "vertex " << i;
      const Vec3f expected = ComputeNocs(w, box);
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(g.nocs[i][k], 0.0f);
        EXPECT_LE(g.nocs[i][k], 1.0f);
        EXPECT_EQ(g.nocs[i][k], expected[k]);
      }
      nocs_union.Extend(ToDouble(g.nocs[i]));
    }
    EXPECT_EQ(front, back) << "identical front and back triangulations";
    EXPECT_GT(seam, 0);
    EXPECT_EQ(front + back + seam, n);
    // Layers separate by the gap mid-panel and meet at seams.
    EXPECT_NEAR(max_abs_y, options.layer_gap_m / 2, 0.15 * options.layer_gap_m);
    if (category == Category::kTshirt || category == Category::kTrousers) {
      EXPECT_GT(left, n / 20);
      EXPECT_NEAR(static_cast<double>(left), right, 0.15 * left) << "left/right balance";
    }
    // Outward normals: front faces look towards -y, back faces towards +y.
    int64_t facing_right_way = 0;
    for (const auto& f : g.faces) {
      const Vec3d a = ToDouble(g.rest_positions[f[0]]), b = ToDouble(g.rest_positions[f[1]]),
                  c = ToDouble(g.rest_positions[f[2]]);
      const Vec3d normal = Cross(b - a, c - a);
      const double side = (a.y + b.y + c.y) / 3;
      if ((side < 0 && normal.y < 0) || (side > 0 && normal.y > 0)) ++facing_right_way;
    }
    EXPECT_GT(facing_right_way, 0.99 * g.triangle_count());
    ExpectAWornShape(g);
  }
  // One shared NOCS space: instances spread over the box, using much of its longest axis.
  const Vec3d extent = nocs_union.Size();
  EXPECT_GT(std::max(extent.x, extent.z), 0.8);
}

// The rest pose is a valid cloth: no edge pierces a triangle (front and back lie a layer gap
// apart and meet only at the seams), for every seed tried.
TEST_P(GeneratorByCategory, TheRestPoseDoesNotIntersectItself) {
  for (uint64_t seed = 0; seed < 8; ++seed) {
    GarmentOptions o;
    o.category = GetParam();
    o.seed = seed;
    const GarmentAsset g = *MakeProceduralGarment(o);
    EXPECT_EQ(CountSelfIntersections(g.faces, g.rest_positions).intersecting_edges, 0)
        << "seed " << seed;
    EXPECT_EQ(CountSelfIntersections(g.faces, g.worn_positions).intersecting_edges, 0)
        << "worn, seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCategories, GeneratorByCategory,
                         ::testing::Values(Category::kTshirt, Category::kTrousers, Category::kTop,
                                           Category::kSkirt),
                         [](const auto& test_info) {
                           return std::string(CategoryName(test_info.param));
                         });

TEST(GeneratorTest, CanonicalBoxesContainTheWornShapesOverTheParameterRangesTightly) {
  for (Category c : AllCategories()) {
    SCOPED_TRACE(CategoryName(c));
    const Box3d fixed = CanonicalBox(c);
    const StatusOr<Box3d> ranges = WornRangeBox(c, 600);
    ASSERT_TRUE(ranges.ok()) << ranges.status().ToString();
    EXPECT_TRUE(fixed.Contains(*ranges))
        << "the contract box must contain every garment; parameter-range box: [" << ranges->min.x
        << " " << ranges->min.y << " " << ranges->min.z << "] .. [" << ranges->max.x << " "
        << ranges->max.y << " " << ranges->max.z << "]";
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(ranges->min[k] - fixed.min[k], 0.02)
          << "axis " << k << " loose: " << ranges->min[k];
      EXPECT_LE(fixed.max[k] - ranges->max[k], 0.02)
          << "axis " << k << " loose: " << ranges->max[k];
    }
    EXPECT_GE(ranges->Size().y, 0.2) << "a three-dimensional NOCS space";
  }
}

TEST(GeneratorTest, SameOptionsGiveIdenticalBytesOtherSeedsDiffer) {
  GarmentOptions options;
  options.category = Category::kTrousers;
  options.seed = 11;
  const std::string a = *EncodeGarmentGlb(*MakeProceduralGarment(options));
  const std::string b = *EncodeGarmentGlb(*MakeProceduralGarment(options));
  EXPECT_TRUE(a == b) << "two calls in one process must give the same bytes";
  options.seed = 12;
  EXPECT_TRUE(a != *EncodeGarmentGlb(*MakeProceduralGarment(options)));
}

TEST(GeneratorTest, VertexTargetIsConfigurable) {
  for (int target : {600, 5000}) {
    GarmentOptions options;
    options.category = Category::kTop;
    options.target_vertices = target;
    auto g = MakeProceduralGarment(options);
    ASSERT_TRUE(g.ok());
    EXPECT_NEAR(static_cast<double>(g->vertex_count()), target, 0.05 * target);
    EXPECT_GE(AnalyzeMesh(g->rest_positions, g->faces).min_angle_deg, 20.0);
  }
}

TEST(GeneratorTest, OverridesShapeTheGarment) {
  GarmentOptions options;
  options.category = Category::kTshirt;
  options.overrides = {{"sleeve_length", 0.64}, {"sleeve_angle", 0}, {"half_width", 0.30}};
  auto g = MakeProceduralGarment(options);
  ASSERT_TRUE(g.ok());
  double max_x = 0;
  for (const Vec3f& p : g->rest_positions) max_x = std::max(max_x, static_cast<double>(p.x));
  // Horizontal sleeve: the cuff reaches half_width + sleeve_length.
  EXPECT_NEAR(max_x, 0.94, 1e-3);
}

TEST(GeneratorTest, CheckRejectsBadOptions) {
  GarmentOptions options;
  options.target_vertices = 50;
  EXPECT_NE(options.Check().message().find("GarmentOptions.target_vertices"), std::string::npos);
  options = GarmentOptions();
  options.layer_gap_m = 0.05;
  EXPECT_NE(options.Check().message().find("GarmentOptions.layer_gap_m"), std::string::npos);
  options = GarmentOptions();
  options.overrides = {{"nonsense", 1}};
  EXPECT_FALSE(MakeProceduralGarment(options).ok());
}

}  // namespace
}  // namespace vrg
