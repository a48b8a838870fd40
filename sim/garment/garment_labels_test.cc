#include "sim/garment/garment_labels.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

// The share of vertices whose inferred label is the generator's (seams: either panel or seam).
struct Agreement {
  double panels = 0, regions = 0;
};

Agreement Compare(const GarmentAsset& truth, const GarmentAsset& inferred) {
  const size_t n = truth.rest_positions.size();
  int64_t panels = 0, regions = 0;
  for (size_t i = 0; i < n; ++i) {
    const Panel t = truth.vertex_panel[i], p = inferred.vertex_panel[i];
    panels += t == p || t == Panel::kSeam || p == Panel::kSeam;
    regions += truth.vertex_region[i] == inferred.vertex_region[i];
  }
  return {double(panels) / n, double(regions) / n};
}

// Procedural garments with their labels taken away get them back from the geometry: from the
// worn shape's normals (as a worn import would) and from the flat pattern alone (a flat import
// whose canonical shape is the pattern).
TEST(GarmentLabels, InferredLabelsMatchTheGenerators) {
  for (Category c : AllCategories()) {
    for (uint64_t seed : {0, 5}) {
      GarmentOptions o;
      o.category = c;
      o.seed = seed;
      o.target_vertices = 1500;
      const GarmentAsset truth = *MakeProceduralGarment(o);
      for (bool worn : {true, false}) {
        GarmentAsset g = truth;
        if (!worn) g.worn_positions.clear();
        g.vertex_panel.assign(g.vertex_panel.size(), Panel::kUnknown);
        g.vertex_region.assign(g.vertex_region.size(), Region::kUnknown);
        const LabelInference r = InferGarmentLabels(&g);
        ASSERT_TRUE(r.panels) << CategoryName(c) << " " << seed << ": " << r.why_not;
        const Agreement a = Compare(truth, g);
        // Seams count as either panel above: they must stay few.
        const double seams =
            double(std::count(g.vertex_panel.begin(), g.vertex_panel.end(), Panel::kSeam)) /
            g.vertex_panel.size();
        EXPECT_LE(seams, 0.12) << CategoryName(c) << " seed " << seed;
        EXPECT_GE(a.panels, worn ? 0.95 : 0.99) << CategoryName(c) << " seed " << seed;
        EXPECT_GE(a.regions, 0.95) << CategoryName(c) << " seed " << seed;
      }
    }
  }
}

TEST(GarmentLabels, AFlippedMeshKeepsItsPanelsAndASingleSheetHasNone) {
  GarmentOptions o;
  o.category = Category::kTop;
  const GarmentAsset truth = *MakeProceduralGarment(o);
  GarmentAsset flipped = truth;
  for (auto& f : flipped.faces) std::swap(f[1], f[2]);  // inward-facing normals
  ASSERT_TRUE(InferGarmentLabels(&flipped).panels);
  EXPECT_GE(Compare(truth, flipped).panels, 0.95);
  // The front layer alone: every face looks one way.
  GarmentAsset sheet = truth;
  sheet.faces.clear();
  for (const auto& f : truth.faces) {
    if (truth.vertex_panel[f[0]] == Panel::kFront || truth.vertex_panel[f[1]] == Panel::kFront ||
        truth.vertex_panel[f[2]] == Panel::kFront)
      sheet.faces.push_back(f);
  }
  const LabelInference r = InferGarmentLabels(&sheet);
  EXPECT_FALSE(r.panels);
  EXPECT_NE(r.why_not.find("do not split into a front layer"), std::string::npos) << r.why_not;
  for (Panel p : sheet.vertex_panel) EXPECT_EQ(p, Panel::kUnknown);
}

}  // namespace
}  // namespace vrg
