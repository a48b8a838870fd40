// What `vrgarment garment info` reports about a garment, as text or JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/garment/mesh_topology.h"
#include "sim/model/garment_asset.h"

namespace vrg {

struct GarmentSummary {
  std::string path;
  const GarmentAsset* asset = nullptr;
  MeshReport mesh;
  Vec3d nocs_min, nocs_max;
  Box3d canonical_extent;  // of the shape NOCS is defined on (canonical_positions), metres
  // E.g. an axis of the canonical shape spanning < 2 % of its largest (a collapsed NOCS axis).
  std::vector<std::string> warnings;
  int64_t panel_counts[kNumPanels] = {};
  int64_t region_counts[kNumRegions] = {};
};

GarmentSummary SummarizeGarment(const GarmentAsset& asset, const std::string& path);

// Keys: path, category, source, seed (null if none), vertex_count, triangle_count, boundary_loops,
// expected_boundary_loops, components, euler_characteristic, edge_manifold, consistently_oriented,
// min_angle_deg, max_angle_deg, mean_edge_m, nocs_min, nocs_max, nocs_shape ("worn"/"flat"),
// canonical_extent_m [x, y, z] (of the NOCS shape), canonical_box {min, max}, layer_gap_m,
// panels {name: count}, regions {name: count}, params {name: value}, warnings [text].
nlohmann::json GarmentSummaryJson(const GarmentSummary& summary);
std::string GarmentSummaryText(const GarmentSummary& summary);

}  // namespace vrg
