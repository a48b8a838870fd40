// Top-down previews of cloth states: one tile per state, the table seen from above (world x to the
// right, world -z up the image), the garment's front panel green and back panel orange (as
// VR-Garment colours them), brighter where higher. Tiles are laid out left to right, top to bottom,
// each with its caption (e.g. the frame, time and phase) above it, under a heading (`title`) and a
// legend line.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/cloth/cloth_sim.h"

namespace vrg {

Status WriteTopDownSheet(const std::string& path, const SimModel& model,
                         const std::vector<std::vector<Vec3d>>& frames,
                         const std::vector<std::string>& captions, const std::string& title,
                         int tile_width = 360, int columns = 3);

}  // namespace vrg
