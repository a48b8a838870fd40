// Top-down previews of cloth states: one tile per state, the table seen from above (world x to the
// right, world -z up the image), the garment's front panel green and back panel orange (as
// VR-Garment colours them), brighter where higher. Tiles are laid out left to right, top to bottom.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/cloth_sim.h"

namespace vrg {

Status WriteTopDownSheet(const std::string& path, const SimModel& model,
                         const std::vector<std::vector<Vec3d>>& frames, int tile_width = 360,
                         int columns = 3);

// An 8-bit RGB image (rows top to bottom, `rgb` = H * W * 3 bytes) as PNG, written atomically
// (temporary file, then rename); creates missing parent directories.
Status WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
// 8-bit grey (channels 1) or RGB (3), rows top to bottom; atomic like WritePngRgb.
Status WritePng(const std::string& path, int width, int height, int channels,
                const uint8_t* pixels);

}  // namespace vrg
