// Generalised winding number of a triangle mesh (Jacobson, Kavan and Sorkine-Hornung 2013): the
// sum of the triangles' signed solid angles over 4 pi; 1 inside a closed mesh, 0 outside, smooth
// across holes. Evaluated with the hierarchical approximation of Barill et al. 2018: a binary
// tree over the triangles whose far clusters contribute as dipoles (area-weighted normal at the
// area centroid) and whose near leaves are summed exactly. This is what VR-Folding's
// instances/<id>/volume/nocs_winding_number_field/128 holds (for the NOCS rest mesh).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace vrg {

class WindingNumber {
 public:
  // `beta`: a cluster is far when the query is more than beta times its radius away (the paper
  // uses 2; 3 measured max |error| 0.034 vs 0.060 on a garment's NOCS mesh, 0.3 s per 128^3).
  WindingNumber(std::vector<Vec3d> vertices, std::vector<std::array<int32_t, 3>> faces,
                double beta = 3.0);
  double At(const Vec3d& p) const;
  double Exact(const Vec3d& p) const;  // brute force over every triangle (tests)

 private:
  struct Node {
    Vec3d center, dipole;  // area centroid, sum of area-weighted normals
    double radius = 0;
    int32_t left = -1, right = -1;  // children, or -1 for a leaf
    int32_t begin = 0, end = 0;     // triangle range of a leaf (in order_)
  };
  int32_t Build(int32_t begin, int32_t end);
  double TriangleSolidAngle(int32_t t, const Vec3d& p) const;

  std::vector<Vec3d> v_;
  std::vector<std::array<int32_t, 3>> f_;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
  std::vector<Vec3d> centroid_, area_normal_;
  double beta_;
};

// The field on an n^3 grid at (i, j, k) / (n - 1) in [0, 1]^3, indexed [x][y][z] (C order), over
// TBB threads.
std::vector<float> WindingNumberGrid(const WindingNumber& w, int n);

}  // namespace vrg
