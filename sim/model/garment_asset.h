// GarmentAsset: the compiled, immutable garment (MuJoCo's mjModel to a garment spec): the flat rest
// mesh the simulator starts from and takes its rest lengths from, the worn shape NOCS is defined
// on, per-vertex NOCS and labels, and where it came from. Produced by the
// procedural generator (garment_generator.h) or the importer (garment_import.h), stored as glTF
// binary (garment_gltf.h), consumed by the simulator, the recorder and the exporters.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/vec.h"
#include "sim/model/garment_types.h"

namespace vrg {

struct GarmentAsset {
  Category category = Category::kTshirt;
  // "procedural" (made by the generator from `seed`) or "imported" (from a user mesh).
  std::string source = "procedural";
  // The generator's seed; empty for imported meshes.
  std::optional<uint64_t> seed;
  // Shape parameters the generator used (name -> value, metres or degrees, see garment_params.h);
  // empty for imported meshes.
  std::map<std::string, double> params;
  // Total front/back layer gap mid-panel (m); 0 for imported meshes.
  double layer_gap_m = 0;

  std::vector<Vec3f> rest_positions;  // (N, 3) the flat pattern, canonical frame, metres
  // (N, 3) the worn shape (canonical frame, metres): what `nocs` and `canonical_box` are defined
  // on, as VR-Folding's NOCS is on CLOTH3D's garments as worn. Empty for garments made before
  // worn shapes existed: their NOCS is of the flat rest_positions (NocsShape::kFlat).
  std::vector<Vec3f> worn_positions;
  std::vector<std::array<int32_t, 3>> faces;  // (F, 3) counter-clockwise seen from outside
  std::vector<Vec3f> nocs;                    // (N, 3) in [0, 1]^3, see ComputeNocs
  std::vector<Panel> vertex_panel;            // (N,)
  std::vector<Region> vertex_region;          // (N,)
  // (N,) the vertex at the same pattern position on the other panel (itself for seam vertices);
  // -1 where unknown (imported meshes).
  std::vector<int32_t> twin;

  // The category-level canonical box the NOCS is normalised by (canonical frame, metres).
  Box3d canonical_box;

  NocsShape nocs_shape() const {
    return worn_positions.empty() ? NocsShape::kFlat : NocsShape::kWorn;
  }
  // The shape NOCS is defined on: worn_positions, or rest_positions for flat-NOCS garments.
  const std::vector<Vec3f>& canonical_positions() const {
    return worn_positions.empty() ? rest_positions : worn_positions;
  }
  int64_t vertex_count() const { return static_cast<int64_t>(rest_positions.size()); }
  int64_t triangle_count() const { return static_cast<int64_t>(faces.size()); }
};

// VR-Folding / GarmentNets NOCS: nocs = (x - c) / max_edge + 0.5 with c and max_edge the centre
// and longest edge of `canonical_box`. One uniform scale keeps the aspect ratio; every point inside
// the box maps into [0, 1]^3 and the box's longest axis spans exactly [0, 1].
Vec3f ComputeNocs(const Vec3f& rest_position, const Box3d& canonical_box);
std::vector<Vec3f> ComputeNocs(const std::vector<Vec3f>& rest_positions,
                               const Box3d& canonical_box);

}  // namespace vrg
