// Topology and quality report of a triangle mesh: what the generator guarantees, what the importer
// checks and what `garment info` prints.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace vrg {

struct MeshReport {
  int64_t vertices = 0;
  int64_t faces = 0;
  int64_t edges = 0;           // unique undirected edges
  int64_t boundary_edges = 0;  // edges with one face
  int boundary_loops = 0;
  int components = 0;                // connected components of faces (through shared edges)
  int64_t euler_characteristic = 0;  // V - E + F (counting only referenced vertices)

  int64_t out_of_range_faces = 0;    // faces with an index outside [0, vertices)
  int64_t repeated_index_faces = 0;  // faces using one vertex twice
  int64_t unreferenced_vertices = 0;
  int64_t nonmanifold_edges = 0;     // edges with more than two faces
  int64_t inconsistent_edges = 0;    // edges traversed twice in the same direction
  int64_t nonmanifold_vertices = 0;  // vertices whose faces form more than one fan

  double min_angle_deg = 0;  // over all non-repeated faces
  double max_angle_deg = 0;
  double min_area = 0;   // m^2
  double mean_edge = 0;  // m

  // Examples for error messages (-1 when there is none).
  int64_t first_out_of_range_face = -1;
  int64_t first_repeated_index_face = -1;
  int64_t first_unreferenced_vertex = -1;
  std::array<int32_t, 2> first_nonmanifold_edge{-1, -1};
  std::array<int32_t, 2> first_inconsistent_edge{-1, -1};
  int64_t first_nonmanifold_vertex = -1;
  int64_t min_angle_face = -1;

  bool EdgeManifold() const { return nonmanifold_edges == 0; }
  bool ConsistentlyOriented() const { return inconsistent_edges == 0; }
  bool Manifold() const {
    return nonmanifold_edges == 0 && nonmanifold_vertices == 0 && out_of_range_faces == 0 &&
           repeated_index_faces == 0;
  }
};

// The three angles of triangle (a, b, c) in degrees (0 for a degenerate corner).
std::array<double, 3> TriangleAnglesDeg(const Vec3d& a, const Vec3d& b, const Vec3d& c);

MeshReport AnalyzeMesh(const std::vector<Vec3f>& positions,
                       const std::vector<std::array<int32_t, 3>>& faces);

}  // namespace vrg
