// The procedural garment generator: (category, seed, options) -> GarmentAsset in the flat T-pose.
//
// Pipeline: SampleParams -> BuildOutline (labelled seams/openings) -> MeshPattern (one quality
// triangulation shared by front and back) -> duplicate into front and back panels, weld along the
// seams, open the openings -> separate the layers by a gap that is 0 at seams -> labels and twins
// -> the worn shape (worn_shape.h, filled by a body of the seed's proportions) -> NOCS of the worn
// shape in the category's canonical box. The vertex budget is met by adjusting the mesh size.
// Deterministic: the same options give bit-identical assets on the same build.
#pragma once

#include <cstdint>

#include "core/status.h"
#include "sim/garment/garment_params.h"
#include "sim/garment/worn_shape.h"
#include "sim/model/garment_asset.h"

namespace vrg {

// Version of the generator's output; bump when the same seed would produce a different mesh.
constexpr int kGarmentGeneratorVersion = 2;

struct GarmentOptions {
  Category category = Category::kTshirt;
  uint64_t seed = 0;
  // Total vertices (front + back - shared seam vertices), met within a few percent; [300, 20000].
  int target_vertices = 2000;
  // Front/back gap mid-panel (m), 0 at seams; (0, kMaxLayerGapM].
  double layer_gap_m = 0.012;
  // Distance from a seam over which the gap opens up to layer_gap_m (m); [0.005, 0.2].
  double gap_ramp_m = 0.04;
  // Smoothing passes over the pattern mesh (see pattern_mesher.h); [0, 100].
  int smoothing_iterations = 10;
  // How the worn shape is made; its body_half_depth_m is not used (BodyHalfDepth of the
  // parameters sets it).
  WornShapeOptions worn;
  // Shape parameters to set instead of drawing them (name -> value, see ParamSpecs).
  GarmentParams overrides;

  Status Check() const;
};

StatusOr<GarmentAsset> MakeProceduralGarment(const GarmentOptions& options);

// Half the depth of the body that fills the worn garment (m): the `body_depth` parameter times the
// radius of a round body of the pattern's girth (front and back each 2 * half width across, at the
// chest for Tshirt and Top, the hips for Trousers, the waist for Skirt).
double BodyHalfDepth(Category category, const GarmentParams& params);

}  // namespace vrg
