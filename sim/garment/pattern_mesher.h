// Quality triangulation of a garment outline: CGAL's constrained Delaunay refinement, then guarded
// centroidal smoothing. CGAL is used only in pattern_mesher.cc.
#pragma once

#include <array>
#include <vector>

#include "core/status.h"
#include "core/vec.h"
#include "sim/garment/garment_outline.h"

namespace vrg {

struct PatternMesherOptions {
  double max_edge_m = 0.03;  // CGAL size bound: no triangle edge longer than this (m)
  // CGAL shape bound B = sin^2(smallest angle); 0.125 guarantees ~20.7 deg where the input allows.
  double shape_bound = 0.125;
  int smoothing_iterations = 10;  // guarded centroidal smoothing passes; 0 = none
};

struct PatternMesh {
  std::vector<Vec2d> vertices;                // (x, z) pattern coordinates
  std::vector<std::array<int32_t, 3>> faces;  // counter-clockwise in (x, z)
  // Per vertex: the outline edge it lies on, or -1 for interior vertices.
  std::vector<int32_t> outline_edge;
  // Per vertex: true if it lies on any seam edge (corners between a seam and an opening count).
  std::vector<bool> on_seam;
};

// Triangulates the inside of `outline`. Guarantees that no interior edge joins two seam vertices
// (such an edge would be duplicated by welding the front and back panels).
StatusOr<PatternMesh> MeshPattern(const Outline& outline, const PatternMesherOptions& options);

}  // namespace vrg
