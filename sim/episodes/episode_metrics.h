// Episode quality metrics for flattening and folding (after SoftGym's ClothFlatten and ClothFold
// and FlingBot's coverage; definitions
// and thresholds in docs/EPISODES.md). All take world positions of the garment's vertices (m, y-up,
// table plane = x-z) and the SimModel that gives the rest pose, panels and the flat reference.
#pragma once

#include <array>
#include <vector>

#include "core/vec.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/cloth/coverage.h"

namespace vrg {

// SoftGym's normalised improvement for flattening: (c_final - c_start) / (1 - c_start), clamped to
// [-1, 1]; 1 = reached full coverage, 0 = no progress.
double NormalizedImprovement(double coverage_start, double coverage_final);

struct AlignmentResult {
  double mean_distance_m = 0;  // mean vertex distance after the best rigid alignment
  double normalized = 0;       // mean_distance_m / sqrt(FlatArea)
  bool mirrored = false;       // the left-right mirrored goal fitted better
};
// Distance to the flat T-pose (Cloth Funnels' "deformable distance"): current and goal vertices
// projected onto the table plane, the best 2-D rotation + translation found by Kabsch, mean
// per-vertex distance; the goal mirrored left-right (a garment lying back up) is tried too.
AlignmentResult AlignmentToFlat(const SimModel& model, const std::vector<Vec3d>& positions);

// The flat T-pose (mirrored left-right when that fits better, as for AlignmentToFlat) moved by
// the best horizontal rigid motion onto `positions`: where each vertex would lie if the garment
// were spread flat where it is now (y = the flat pose's height on the table). A least-squares
// fit: a flap folded over pulls it towards itself by a fraction of the flap's share of vertices.
std::vector<Vec3d> FlatGoalInPlace(const SimModel& model, const std::vector<Vec3d>& positions);

// A fold: vertices on the moving side of a line in the pattern plane (canonical x-z) are folded
// over it onto the stationary side.
struct FoldLine {
  Vec2d point;      // a point of the line (canonical x, z; m)
  Vec2d direction;  // along the line; the moving side is to its left (counter-clockwise normal)
  // Signed distance of a pattern point from the line (m): > 0 on the moving side.
  double Side(const Vec2d& p) const;
};

// The rest pose folded exactly along `lines` in turn: each fold mirrors the vertices on its moving
// side (in the pattern) across its line, rigidly, in the table plane (x, z; y is the rest pose's).
// Its Coverage is what a perfect volunteer would reach with the fold rule: the reference for
// coverage after a fold (docs/EPISODES.md).
std::vector<Vec3d> ExactFolds(const SimModel& model, const std::vector<FoldLine>& lines);

struct FoldPairs {
  std::vector<std::array<int32_t, 2>> pairs;  // (moving vertex, stationary vertex that it meets)
  std::vector<int32_t> stationary;            // vertices that should not move
};
// A moving vertex on `panel` (seam vertices count for both panels) meets the stationary vertex on
// the same panel nearest its mirror image across the line in the pattern; pairs whose mirror image
// falls outside the pattern (no vertex within one mean edge) are left out. `allowed` (optional,
// one flag per vertex) restricts both ends, e.g. to the layer on top of a folded stack. For a
// front-up garment's first fold use Panel::kFront.
FoldPairs MakeFoldPairs(const SimModel& model, const FoldLine& line, Panel panel = Panel::kFront,
                        const std::vector<bool>* allowed = nullptr);

// Vertices on the top of the garment as seen from above: no other vertex within `radius_m`
// horizontally lies more than `clearance_m` above it.
std::vector<bool> TopExposedVertices(const std::vector<Vec3d>& positions, double radius_m = 0.012,
                                     double clearance_m = 0.004);

// Mean distance between the paired vertices (m).
double FoldPairDistance(const FoldPairs& fold, const std::vector<Vec3d>& positions);
// Mean displacement of the stationary vertices from `before` to `after` (m).
double StationaryDrift(const FoldPairs& fold, const std::vector<Vec3d>& before,
                       const std::vector<Vec3d>& after);

// The horizontal rigid motion (table plane x-z) that best carries each pair's moving vertex onto
// its stationary partner (2-D Kabsch): where the moved layer should be slid to.
struct FoldPairFit {
  Vec2d moving_centroid;  // (x, z) of the moving vertices (m)
  Vec2d translation;      // stationary centroid - moving centroid (x, z; m)
  double angle_rad = 0;   // about +y, applied about moving_centroid (x' = cos x - sin z, ...)
  double residual_m = 0;  // mean pair distance once the moving vertices are so moved (3-D)
  // Where the motion takes point p (x, z).
  Vec2d Apply(const Vec2d& p) const;
};
FoldPairFit FitFoldPairs(const FoldPairs& fold, const std::vector<Vec3d>& positions);

}  // namespace vrg
