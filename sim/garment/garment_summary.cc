#include "sim/garment/garment_summary.h"

#include <algorithm>
#include <cstdio>

namespace vrg {
namespace {

nlohmann::json Vec(const Vec3d& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

std::string Fmt(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

// A warning for each axis of the canonical shape that spans less than 2 % of the largest: NOCS
// along it is (nearly) constant.
void CheckCanonicalExtent(GarmentSummary* s) {
  const Box3d& b = s->canonical_extent;
  const Vec3d e = b.max - b.min;
  const double largest = std::max({e.x, e.y, e.z});
  const char* axes = "xyz";
  for (int k = 0; k < 3; ++k) {
    if (e[k] < 0.02 * largest) {
      s->warnings.push_back(Fmt("the canonical shape spans %.4f m along ", e[k]) + axes[k] +
                            Fmt(", under 2 %% of its largest extent %.3f m: NOCS along that axis "
                                "carries no shape",
                                largest));
    }
  }
}

}  // namespace

GarmentSummary SummarizeGarment(const GarmentAsset& asset, const std::string& path) {
  GarmentSummary s;
  s.path = path;
  s.asset = &asset;
  s.mesh = AnalyzeMesh(asset.rest_positions, asset.faces);
  Box3d nocs;
  for (const Vec3f& q : asset.nocs) nocs.Extend(ToDouble(q));
  if (!nocs.Empty()) {
    s.nocs_min = nocs.min;
    s.nocs_max = nocs.max;
  }
  for (const Vec3f& p : asset.canonical_positions()) s.canonical_extent.Extend(ToDouble(p));
  if (!s.canonical_extent.Empty()) CheckCanonicalExtent(&s);
  for (Panel p : asset.vertex_panel) ++s.panel_counts[static_cast<int>(p)];
  for (Region r : asset.vertex_region) ++s.region_counts[static_cast<int>(r)];
  return s;
}

nlohmann::json GarmentSummaryJson(const GarmentSummary& s) {
  const GarmentAsset& g = *s.asset;
  nlohmann::json j;
  j["path"] = s.path;
  j["category"] = CategoryName(g.category);
  j["source"] = g.source;
  j["seed"] = g.seed ? nlohmann::json(*g.seed) : nlohmann::json(nullptr);
  j["vertex_count"] = g.vertex_count();
  j["triangle_count"] = g.triangle_count();
  j["boundary_loops"] = s.mesh.boundary_loops;
  j["expected_boundary_loops"] = ExpectedBoundaryLoops(g.category);
  j["components"] = s.mesh.components;
  j["euler_characteristic"] = s.mesh.euler_characteristic;
  j["edge_manifold"] = s.mesh.EdgeManifold();
  j["consistently_oriented"] = s.mesh.ConsistentlyOriented();
  j["min_angle_deg"] = s.mesh.min_angle_deg;
  j["max_angle_deg"] = s.mesh.max_angle_deg;
  j["mean_edge_m"] = s.mesh.mean_edge;
  j["nocs_min"] = Vec(s.nocs_min);
  j["nocs_max"] = Vec(s.nocs_max);
  j["nocs_shape"] = NocsShapeName(g.nocs_shape());
  j["canonical_extent_m"] = Vec(s.canonical_extent.max - s.canonical_extent.min);
  j["canonical_box"] = {{"min", Vec(g.canonical_box.min)}, {"max", Vec(g.canonical_box.max)}};
  j["layer_gap_m"] = g.layer_gap_m;
  j["warnings"] = s.warnings;
  nlohmann::json panels = nlohmann::json::object(), regions = nlohmann::json::object();
  for (int i = 0; i < kNumPanels; ++i) {
    if (s.panel_counts[i]) panels[PanelName(static_cast<Panel>(i))] = s.panel_counts[i];
  }
  for (int i = 0; i < kNumRegions; ++i) {
    if (s.region_counts[i]) regions[RegionName(static_cast<Region>(i))] = s.region_counts[i];
  }
  j["panels"] = panels;
  j["regions"] = regions;
  j["params"] = g.params;
  return j;
}

std::string GarmentSummaryText(const GarmentSummary& s) {
  const GarmentAsset& g = *s.asset;
  std::string out = s.path + "\n";
  out += "  category        " + std::string(CategoryName(g.category)) + " (" + g.source +
         (g.seed ? ", seed " + std::to_string(*g.seed) : std::string()) + ")\n";
  out += "  vertices        " + std::to_string(g.vertex_count()) + "\n";
  out += "  triangles       " + std::to_string(g.triangle_count()) + "\n";
  out += "  boundary loops  " + std::to_string(s.mesh.boundary_loops) + " (expected " +
         std::to_string(ExpectedBoundaryLoops(g.category)) + ")\n";
  out += "  topology        " +
         std::string(s.mesh.EdgeManifold() ? "edge-manifold" : "NON-MANIFOLD") + ", " +
         (s.mesh.ConsistentlyOriented() ? "consistently oriented" : "INCONSISTENT orientation") +
         ", " + std::to_string(s.mesh.components) + " component(s)\n";
  out += Fmt("  angles          min %.2f deg, max %.2f deg; mean edge %.4f m\n",
             s.mesh.min_angle_deg, s.mesh.max_angle_deg, s.mesh.mean_edge);
  const Vec3d e = s.canonical_extent.max - s.canonical_extent.min;
  out += "  canonical shape " + std::string(NocsShapeName(g.nocs_shape())) +
         Fmt(", extent %.3f x %.3f x %.3f m\n", e.x, e.y, e.z);
  out += "  nocs            " + Fmt("[%.4f %.4f %.4f]", s.nocs_min.x, s.nocs_min.y, s.nocs_min.z) +
         " .. " + Fmt("[%.4f %.4f %.4f]", s.nocs_max.x, s.nocs_max.y, s.nocs_max.z) + "\n";
  out +=
      "  canonical box   " +
      Fmt("[%.3f %.3f %.3f]", g.canonical_box.min.x, g.canonical_box.min.y, g.canonical_box.min.z) +
      " .. " +
      Fmt("[%.3f %.3f %.3f]", g.canonical_box.max.x, g.canonical_box.max.y, g.canonical_box.max.z) +
      " m\n";
  std::string panels, regions;
  for (int i = 0; i < kNumPanels; ++i) {
    if (s.panel_counts[i]) {
      panels += (panels.empty() ? "" : ", ") + std::string(PanelName(static_cast<Panel>(i))) + " " +
                std::to_string(s.panel_counts[i]);
    }
  }
  for (int i = 0; i < kNumRegions; ++i) {
    if (s.region_counts[i]) {
      regions += (regions.empty() ? "" : ", ") + std::string(RegionName(static_cast<Region>(i))) +
                 " " + std::to_string(s.region_counts[i]);
    }
  }
  out += "  panels          " + panels + "\n";
  out += "  regions         " + regions + "\n";
  if (!g.params.empty()) {
    std::string params;
    for (const auto& [k, v] : g.params) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%s=%.4g", k.c_str(), v);
      params += (params.empty() ? "" : " ") + std::string(buf);
    }
    out += "  params          " + params + "\n";
  }
  for (const std::string& w : s.warnings) out += "  warning         " + w + "\n";
  return out;
}

}  // namespace vrg
