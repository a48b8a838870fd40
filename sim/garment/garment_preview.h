// `garment make --preview`: one labelled PNG of a garment, coloured by NOCS (r, g, b = x, y, z)
// and shaded by a light at the viewer: the flat pattern from the front, then the worn (canonical)
// shape from the front, the wearer's left side and above. Orthographic views share one scale.
#pragma once

#include <string>

#include "core/status.h"
#include "sim/model/garment_asset.h"

namespace vrg {

Status WriteGarmentPreview(const std::string& path, const GarmentAsset& garment,
                           int tile_pixels = 320);

}  // namespace vrg
