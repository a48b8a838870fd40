// The exact self-intersection statistic of a triangle mesh: the edges that pierce a triangle of
// the same mesh that they do not touch (share no vertex with). A physically valid cloth has none;
// closeness statistics (ClothStats::self_overlap_pairs) cannot tell a layer lying on another from
// one passing through it, this can.
//
// Exact and the same on every machine: positions are snapped to a grid of 2^-24 m (60 nm, finer
// than float32 resolves at 0.5 m and beyond) and every orientation test is an integer determinant
// in 128-bit arithmetic, so no rounding decides a sign. An edge that only touches a triangle (an
// end point on it, or lying in its plane) does not pierce it. Broad phase: a uniform grid of the
// triangles' boxes, one cell per mean edge length.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/vec.h"

namespace vrg {

struct SelfIntersection {
  int64_t intersecting_edges = 0;  // edges that pierce at least one non-adjacent triangle
  int64_t pairs = 0;               // (edge, triangle) pairs that cross
  int64_t skipped_vertices = 0;    // non-finite or beyond +-64 m: their edges and faces left out
};

// The statistic over a sequence of frames (an episode's, a recording's).
struct SelfIntersectionTrack {
  int64_t frames = 0;           // frames counted
  int64_t frames_with_any = 0;  // of those, frames with an intersecting edge
  int64_t max_edges = 0;        // the most intersecting edges in a frame
  int64_t final_edges = 0;      // in the last frame
  void Add(int64_t intersecting_edges);
  // {"frames", "frames_with_any", "max_intersecting_edges", "final_intersecting_edges"}.
  nlohmann::json ToJson() const;
};

// Reusable: keeps the edge list and the grid between calls on the same mesh (one per thread).
class SelfIntersectionCounter {
 public:
  explicit SelfIntersectionCounter(const std::vector<std::array<int32_t, 3>>& faces);
  template <typename Vec3>
  SelfIntersection Count(const std::vector<Vec3>& x);
  // Every (edge, triangle) pair tested, no broad phase: the reference for tests.
  template <typename Vec3>
  SelfIntersection CountBruteForce(const std::vector<Vec3>& x);
  // The edges (vertex pairs, lower index first) in the order the counts refer to.
  const std::vector<std::array<int32_t, 2>>& edges() const { return edges_; }
  // After Count: whether edge e pierces some triangle.
  const std::vector<uint8_t>& piercing() const { return piercing_; }

  // A box in grid units.
  struct Box {
    std::array<int64_t, 3> lo, hi;
    bool Overlaps(const Box& o) const {
      for (int k = 0; k < 3; ++k) {
        if (hi[k] < o.lo[k] || o.hi[k] < lo[k]) return false;
      }
      return true;
    }
  };

 private:
  using Point = std::array<int64_t, 3>;  // grid units
  bool Snap(const double* p, Point* q) const;
  void SnapAll(const std::vector<double>& xyz, SelfIntersection* r);
  bool Pierces(const std::array<int32_t, 2>& e, const std::array<int32_t, 3>& t) const;
  // Count's steps: positions into xyz_; snapped, every pair tested (brute force) or the grid built
  // (cell = mean edge, grid units) and each edge tested against the faces of the cells its box
  // covers.
  template <typename Vec3>
  void Load(const std::vector<Vec3>& x);
  SelfIntersection CountSnapped(bool brute_force);
  bool UsableEdge(size_t ei) const;  // both ends snapped
  bool UsableFace(size_t fi) const;
  void TestPair(size_t ei, size_t fi, SelfIntersection* r);
  int64_t CellSize() const;
  void BuildGrid(int64_t cell);
  void TestNearPairs(int64_t cell, SelfIntersection* r);

  const std::vector<std::array<int32_t, 3>>& faces_;
  std::vector<std::array<int32_t, 2>> edges_;
  std::vector<Point> q_;
  std::vector<uint8_t> valid_, piercing_;
  std::vector<double> xyz_;
  // The grid: per cell its faces (cell_start_ into cell_faces_), by counting sort.
  std::vector<uint32_t> cell_start_, cell_faces_, cell_fill_;
  uint32_t mask_ = 0;               // cell hash table size - 1
  std::vector<int32_t> last_edge_;  // per face: the edge that tested it last (dedup)
  std::vector<Box> face_boxes_;
  std::vector<std::array<int64_t, 6>> face_cells_;  // per face: its cell range
  std::vector<int32_t> big_faces_;                  // faces over too many cells for the grid
};

template <typename Vec3>
void SelfIntersectionCounter::Load(const std::vector<Vec3>& x) {
  xyz_.resize(3 * x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    xyz_[3 * i] = x[i].x, xyz_[3 * i + 1] = x[i].y, xyz_[3 * i + 2] = x[i].z;
  }
}

template <typename Vec3>
SelfIntersection SelfIntersectionCounter::Count(const std::vector<Vec3>& x) {
  Load(x);
  return CountSnapped(false);
}

template <typename Vec3>
SelfIntersection SelfIntersectionCounter::CountBruteForce(const std::vector<Vec3>& x) {
  Load(x);
  return CountSnapped(true);
}

// One-off count (builds a counter).
template <typename Vec3>
SelfIntersection CountSelfIntersections(const std::vector<std::array<int32_t, 3>>& faces,
                                        const std::vector<Vec3>& x) {
  SelfIntersectionCounter counter(faces);
  return counter.Count(x);
}

}  // namespace vrg
