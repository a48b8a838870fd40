// A non-rigid mesh tracker (CPU): the instance's canonical mesh is deformed to each frame's points.
//
// First frame: each point's (given) NOCS is located on the canonical NOCS mesh (nearest surface
// point); a similarity transform (Umeyama) from NOCS to task space initialises every vertex, then
// the deformation is solved. Next frames: ICP-like, each new point corresponds to its closest point
// on the previous frame's deformed mesh (2 rounds). Each solve minimises
//   sum_c |B_c X - p_c|^2 + lambda sum_edges |(X_i - X_j) - (R_i - R_j)|^2
// over the vertex positions X (B_c: barycentric row of correspondence c, R: the reference shape,
// i.e. the previous frame), by conjugate gradients, so unobserved (occluded) parts keep their shape
// and follow the observed ones. Query NOCS points are located on the NOCS mesh once and read out by
// barycentric interpolation of X; a point's predicted NOCS is the NOCS at its mesh location.
#pragma once

#include <memory>

#include "validation/tracking_eval.h"

namespace vrg {

std::unique_ptr<Tracker> MakeMeshTracker();

}  // namespace vrg
