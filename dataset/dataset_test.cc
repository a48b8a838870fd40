#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "core/random.h"
#include "core/test_util.h"
#include "dataset/numpy_random.h"
#include "dataset/splits.h"
#include "dataset/vrfolding_layout.h"
#include "dataset/winding_number.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

std::string RunCommand(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  size_t n;
  while (p && (n = fread(buf, 1, sizeof(buf), p.get())) > 0) out.append(buf, n);
  return out;
}

TEST(NumpyRandom, PermutationMatchesNumpyForManySizesAndSeeds) {
  // numpy's own answer, one line per (seed, n).
  const std::string py =
      "import numpy as np\n"
      "for seed in [0, 1, 2, 7, 42, 123, 2**31 - 1, 2**32 - 1]:\n"
      "  for n in list(range(0, 40)) + [100, 255, 256, 257, 1000, 4097]:\n"
      "    print(seed, n, ' '.join(map(str, np.random.RandomState(seed).permutation(n))))\n";
  const std::string out = RunCommand("/usr/bin/python3 -c \"" + py + "\"");
  ASSERT_FALSE(out.empty()) << "python3 with numpy is required (scripts/setup installs it)";
  std::istringstream lines(out);
  std::string line;
  int checked = 0;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    uint64_t seed;
    int64_t n;
    in >> seed >> n;
    std::vector<int64_t> want;
    int64_t v;
    while (in >> v) want.push_back(v);
    EXPECT_EQ(NumpyLegacyRandomState(static_cast<uint32_t>(seed)).Permutation(n), want)
        << "seed " << seed << " n " << n;
    ++checked;
  }
  EXPECT_EQ(checked, 8 * 46);
}

TEST(Splits, GarmentTrackingCountsAndDeterminism) {
  std::vector<std::string> ids;
  for (int i = 0; i < 23; ++i) ids.push_back(std::to_string(10000 + 7 * i));
  ids.push_back(ids[3]);  // duplicates count once
  StatusOr<Splits> s = GarmentTrackingSplit(ids, {8, 1, 1}, 0);
  ASSERT_TRUE(s.ok());
  // int(0.8 * 23) = 18, int(0.1 * 23) = 2 twice, remainder 1 to train.
  EXPECT_EQ(s->train.size(), 19u);
  EXPECT_EQ(s->val.size(), 2u);
  EXPECT_EQ(s->test.size(), 2u);
  std::vector<std::string> all = s->train;
  all.insert(all.end(), s->val.begin(), s->val.end());
  all.insert(all.end(), s->test.begin(), s->test.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all.size(), 23u);
  EXPECT_EQ(std::unique(all.begin(), all.end()), all.end());
  EXPECT_EQ(GarmentTrackingSplit(ids, {8, 1, 1}, 0)->test, s->test);
  EXPECT_NE(GarmentTrackingSplit(ids, {8, 1, 1}, 5)->train, s->train);
  EXPECT_FALSE(GarmentTrackingSplit(ids, {0, 0, 0}, 0).ok());
}

TEST(Splits, HashSplitIsStableAsTheDatasetGrows) {
  std::vector<std::string> ids;
  for (int i = 0; i < 2000; ++i) ids.push_back(std::to_string(i));
  StatusOr<Splits> all = HashSplit(ids, {8, 1, 1}, "salt");
  ASSERT_TRUE(all.ok());
  EXPECT_NEAR(all->test.size(), 200, 45);
  EXPECT_NEAR(all->val.size(), 200, 45);
  // Half the ids: each keeps its split.
  std::vector<std::string> half(ids.begin(), ids.begin() + 1000);
  StatusOr<Splits> part = HashSplit(half, {8, 1, 1}, "salt");
  for (const std::string& id : part->test) {
    EXPECT_TRUE(std::binary_search(all->test.begin(), all->test.end(), id)) << id;
  }
}

std::vector<std::array<int32_t, 3>> CubeFaces(std::vector<Vec3d>* v) {
  // A closed unit cube around (0.5, 0.5, 0.5), outward-facing triangles.
  *v = {};
  for (int i = 0; i < 8; ++i)
    v->push_back({0.25 + 0.5 * (i & 1), 0.25 + 0.5 * ((i >> 1) & 1), 0.25 + 0.5 * ((i >> 2) & 1)});
  return {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

TEST(WindingNumber, InsideOneOutsideZeroAndTreeMatchesExact) {
  std::vector<Vec3d> v;
  const auto f = CubeFaces(&v);
  const WindingNumber w(v, f);
  EXPECT_NEAR(w.Exact({0.5, 0.5, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(w.Exact({0.3, 0.7, 0.6}), 1.0, 1e-12);
  EXPECT_NEAR(w.Exact({0.9, 0.5, 0.5}), 0.0, 1e-12);
  EXPECT_NEAR(w.Exact({5, -3, 2}), 0.0, 1e-12);
  // A finely tessellated sphere: the tree approximation vs the exact sum.
  std::vector<Vec3d> sv;
  std::vector<std::array<int32_t, 3>> sf;
  const int nu = 40, nv = 20;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      sv.push_back({0.5 + 0.3 * std::sin(th) * std::cos(ph),
                    0.5 + 0.3 * std::sin(th) * std::sin(ph), 0.5 + 0.3 * std::cos(th)});
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i, b = j * nu + (i + 1) % nu, c = (j + 1) * nu + i,
                d = (j + 1) * nu + (i + 1) % nu;
      sf.push_back({a, c, b});
      sf.push_back({b, c, d});
    }
  }
  const WindingNumber ws(sv, sf);
  Rng rng(1);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    const Vec3d p(rng.Uniform(), rng.Uniform(), rng.Uniform());
    worst = std::max(worst, std::abs(ws.At(p) - ws.Exact(p)));
    const double r = Norm(p - Vec3d(0.5, 0.5, 0.5));
    if (std::abs(r - 0.3) > 0.02) {
      EXPECT_NEAR(ws.Exact(p), r < 0.3 ? 1.0 : 0.0, 0.02);
    }
  }
  EXPECT_LT(worst, 0.04);
  // The grid: [x][y][z] at k / (n - 1).
  const std::vector<float> grid = WindingNumberGrid(ws, 17);
  EXPECT_NEAR(grid[(8 * 17 + 8) * 17 + 8], 1.0, 0.05);  // the centre
  EXPECT_NEAR(grid[0], 0.0, 0.05);
}

// The fraction of a winding-number grid's voxels inside (> 0.5).
double InsideFraction(const std::vector<Vec3f>& nocs, const GarmentAsset& g, int n) {
  std::vector<Vec3d> v;
  for (const Vec3f& q : nocs) v.push_back(ToDouble(q));
  const std::vector<float> grid = WindingNumberGrid(WindingNumber(v, g.faces), n);
  int64_t inside = 0;
  for (float w : grid) inside += w > 0.5f;
  return static_cast<double>(inside) / grid.size();
}

// What the dataset's instances/<id>/volume holds: the worn shape of every category encloses a
// volume; the flat pattern (NOCS of the rest positions in the same box) does not.
TEST(WindingNumber, EveryCategorysWornShapeEnclosesAVolumeTheFlatPatternNone) {
  for (Category c : AllCategories()) {
    SCOPED_TRACE(CategoryName(c));
    GarmentOptions o;
    o.category = c;
    o.target_vertices = 600;
    const GarmentAsset g = *MakeProceduralGarment(o);
    const double worn = InsideFraction(g.nocs, g, 32);
    const double flat = InsideFraction(ComputeNocs(g.rest_positions, g.canonical_box), g, 32);
    EXPECT_GT(worn, 0.003) << "worn";  // Tshirt 0.6 %: its NOCS cube spans the arms
    EXPECT_LT(flat, 0.001) << "flat";
  }
}

// The layout's table is complete, in enum order, and docs/DATASET.md lists exactly its arrays
// with the same shape, dtype and content.
TEST(VrFoldingLayout, DocumentMatchesTheTable) {
  const std::vector<SampleArrayInfo>& arrays = VrFoldingSampleArrays();
  for (size_t i = 0; i < arrays.size(); ++i) {
    EXPECT_EQ(static_cast<size_t>(arrays[i].id), i) << arrays[i].name << " out of enum order";
  }
  const std::vector<std::vector<std::string>> rows = testing::MarkdownTableRows(
      std::string(VRG_DOCS) + "/DATASET.md", "| array | shape | dtype | content |");
  ASSERT_EQ(rows.size(), arrays.size()) << "sample arrays in docs/DATASET.md";
  for (size_t i = 0; i < rows.size(); ++i) {
    const SampleArrayInfo& a = arrays[i];
    ASSERT_EQ(rows[i].size(), 4u) << "row " << i;
    EXPECT_EQ(rows[i][0], "`" + std::string(a.name) + "`");
    EXPECT_EQ(rows[i][1], testing::ShapeAsDocumented(a.shape)) << a.name;
    EXPECT_EQ(rows[i][2], std::string(ZarrDtypeString(a.dtype)).substr(1)) << a.name;
    EXPECT_EQ(rows[i][3], a.meaning) << a.name;
  }
  EXPECT_EQ(SampleArrayColumns(SampleArray::kPoint), 3);
  EXPECT_EQ(SampleArrayColumns(SampleArray::kCls), -1);
  EXPECT_EQ(SampleArrayColumns(SampleArray::kLeftHandRot), 4);
}

}  // namespace
}  // namespace vrg
