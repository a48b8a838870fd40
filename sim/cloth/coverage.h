// Coverage: the garment's top-down projected area on the table plane (world x-z), with triangles
// rasterised on a fine grid (robust to vertex spacing), over the same measure of the garment laid
// flat in its T-pose. 1 = as spread out as the flat garment; a heap is far below.
#pragma once

#include <array>
#include <vector>

#include "core/vec.h"
#include "sim/cloth/cloth_sim.h"

namespace vrg {

// Projected area (m^2) of the triangles onto the x-z plane, rasterised at `cell_m` (cell centres
// inside any triangle count). Allocates a grid over the mesh's x-z bounds.
double ProjectedAreaXZ(const std::vector<Vec3d>& positions,
                       const std::vector<std::array<int32_t, 3>>& faces, double cell_m = 0.005);

// The rest mesh laid flat on the table in its T-pose (FlatOnTable at height 0).
std::vector<Vec3d> FlatPositions(const SimModel& model);
// Top-down projected area of the garment laid flat in its T-pose (m^2): the coverage reference.
double FlatArea(const SimModel& model);
// ProjectedAreaXZ(positions) / FlatArea: 1 = as spread out as the flat T-pose.
double Coverage(const SimModel& model, const std::vector<Vec3d>& positions);

}  // namespace vrg
