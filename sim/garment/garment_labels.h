// Labels for imported garments, inferred from the geometry where it allows: the front and back
// panels from the faces' normals against the canonical frame (front faces look towards -y), seams
// where a vertex's faces disagree, and the regions from the category's layout in the pattern
// plane (sleeves beyond the hem's width, legs below the crotch). A mesh whose faces do not split
// into two facing layers (a single sheet, a shape lying on its side) keeps Panel::kUnknown, and
// the reason says why; folding refuses such a garment.
#pragma once

#include <string>

#include "sim/model/garment_asset.h"

namespace vrg {

struct LabelInference {
  bool panels = false;   // front and back panels found
  bool regions = false;  // regions other than kUnknown assigned
  std::string why_not;   // when !panels: what the geometry lacks
};

// Sets vertex_panel and vertex_region of `garment` (its faces, canonical and rest positions);
// twins stay -1.
LabelInference InferGarmentLabels(GarmentAsset* garment);

}  // namespace vrg
