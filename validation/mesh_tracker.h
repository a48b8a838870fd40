// A non-rigid mesh tracker (CPU): the instance's canonical mesh is deformed to each frame's points.
//
// First frame: each point's (given) NOCS is located on the canonical NOCS mesh (nearest surface
// point); a similarity transform (Umeyama) from NOCS to task space initialises every vertex, then
// the deformation is solved. Next frames: the mesh is predicted forward (damped constant velocity),
// then ICP-like rounds: each new point corresponds to its closest point on the current mesh, and
// each solve minimises
//   sum_c |B_c X - p_c|^2 + lambda sum_edges |(X_i - X_j) - Rot_e (R_i - R_j)|^2
// over the vertex positions X (B_c: barycentric row of correspondence c, R: the reference shape,
// i.e. the previous frame, Rot_e the mean of the edge's per-vertex ARAP rotations), by conjugate
// gradients, so unobserved (occluded) parts keep their shape and follow the observed ones. A
// point's predicted NOCS is the NOCS at its mesh location: NOCS travel frame to frame through the
// mesh. Query NOCS points are located on the NOCS mesh once and read out by barycentric
// interpolation of X (or at the observed points when their NOCS are near).
#pragma once

#include <memory>

#include "validation/tracker.h"

namespace vrg {

struct MeshTrackerOptions {
  // Each frame starts from the previous mesh plus half its last motion (constant velocity,
  // damped), so closest points see where a moving layer is going rather than where it was.
  bool predict_velocity = true;
  // As-rigid-as-possible regulariser: the reference edges are turned by per-vertex rotations
  // fitted before each solve, so a layer that folds over is not pulled back to its old
  // orientation. false = the plain edge-difference regulariser.
  bool arap = true;
  int rounds = 6;             // closest-point + solve rounds per frame, at most
  double converged_m = 5e-4;  // fewer once no vertex moves more than this in a round (m)
  int cg_iterations = 60;     // conjugate-gradient iterations per solve
  double lambda = 1.0;        // regulariser weight per edge vs 1 per correspondence
  // A query point whose 4 NOCS-nearest input points lie within this NOCS distance is read out at
  // their mean position instead of on the fitted mesh; 0 = always the mesh.
  double visible_readout_nocs = 0.05;
};

std::unique_ptr<Tracker> MakeMeshTracker(const MeshTrackerOptions& options = {});

}  // namespace vrg
