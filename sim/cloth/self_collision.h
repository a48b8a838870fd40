// Cloth self-collision, ours (Bullet 3.24's classic world has none for a single body): after every
// substep, each vertex is kept at least `thickness` away from every triangle that is not its
// neighbour, with position and velocity corrections split by inverse mass.
//
// Broad phase: a spatial hash (Teschner et al. 2003) of triangle boxes expanded by the thickness
// plus a skin, built by counting sort into preallocated arrays (no allocation per pass; the boxes
// as a structure of arrays, tested 8 per instruction with AVX2 where the CPU has it), and from it
// a list of candidate vertex-triangle pairs. As in molecular dynamics' Verlet lists, the list is
// reused while no vertex has moved more than half the skin since it was built: a pair closer than
// the thickness now was closer than thickness + skin then, so it is in the list. A resting or
// slowly moving garment therefore pays for the narrow phase alone; while the list would not last
// kProbePasses passes (a fling) it is built without a skin every pass instead. Narrow phase: a
// plane-distance reject and a box reject, evaluated without branches a few pairs at a time (most
// pairs fail them), then the exact point-triangle distance for the survivors. Neighbour filters:
// (1) a vertex and a triangle on the same panel side (front or back; seams count as both) whose
// rest positions are within two mean edges never collide: bending keeps such pattern neighbours
// apart, and skipping them cheaply removes most candidates; (2) any pair whose closest points were
// closer than `thickness * rest_exclusion` in the rest pose never collides (1-rings, seams, the
// layer gap next to seams), so the rest state is collision-free by construction. Meshes without
// panel labels use (2) alone.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace vrg {

struct SelfCollisionStats {
  int64_t candidate_pairs = 0;  // vertex-triangle pairs tested exactly
  int64_t corrections = 0;      // pairs pushed apart
  int64_t overflow = 0;         // triangle cells or candidates dropped: arrays full (warning)
  int64_t listed_pairs = 0;     // candidate pairs in the (possibly reused) list
  bool rebuilt = false;         // the candidate list was rebuilt in this pass
  bool fast_motion = false;     // built without a skin: the cloth moves too fast to reuse it
};

class SelfCollision {
 public:
  static constexpr uint8_t kSideFront = 0, kSideBack = 1, kSideSeam = 2, kSideUnknown = 3;

  // Preallocates for this mesh. `rest` is the rest pose (m), `vertex_side` the panel side of each
  // vertex (kSide*); the cell size is mean_edge_m + thickness_m + skin_m. `skin_m` 0 rebuilds the
  // candidate list every pass. The arrays must outlive this.
  SelfCollision(const std::vector<Vec3d>& rest, const std::vector<std::array<int32_t, 3>>& faces,
                const std::vector<uint8_t>& vertex_side, double mean_edge_m, double thickness_m,
                double skin_m);

  // How the list build tests a bucket's boxes: one at a time, or 8 per instruction with AVX2 (the
  // default where the CPU has it; AVX-512's 16 measured no faster). Both give the same candidates
  // in the same order, so results do not depend on the CPU.
  enum class Scan { kScalar, kAvx2 };
  Scan scan() const { return scan_; }
  // Uses `scan` if the CPU has it and returns whether it does (for tests and benchmarks).
  bool UseScan(Scan scan);

  // Whether the narrow phase evaluates its rejects for a few pairs at a time, without branches
  // (the default), or for one pair at a time. Both give bit-identical results; one at a time is
  // the reference for tests and benchmarks.
  void BatchRejects(bool batched) { batched_rejects_ = batched; }

  // One pass over positions `x` and velocities `v` (both modified). `inv_mass` 0 = immovable.
  // `x_start` (may be null) are the positions at the substep's start, free of intersections: a
  // vertex that has since crossed a triangle is then pushed back to the side it started on.
  SelfCollisionStats Resolve(double thickness_m, double rest_exclusion, double friction,
                             const double* inv_mass, Vec3d* x, Vec3d* v,
                             const Vec3d* x_start = nullptr);

 private:
  uint32_t Hash(int32_t ix, int32_t iy, int32_t iz) const {
    return (static_cast<uint32_t>(ix) * 73856093u ^ static_cast<uint32_t>(iy) * 19349663u ^
            static_cast<uint32_t>(iz) * 83492791u) &
           mask_;
  }

  // Rebuilds the hash and the candidate list for positions `x` with boxes expanded by `reach`.
  // False when the candidate list filled up (pairs were dropped).
  bool Build(double reach, const Vec3d* x, SelfCollisionStats* stats);
  // Build's steps. Pass 1: each triangle's cell range, bucket counts and the entries (bucket,
  // face) in fill order; the number of entries found. Pass 2: the buckets filled, and the boxes
  // beside their faces; false when an entry was dropped. Then the candidate pairs; false when the
  // list filled up.
  size_t HashTriangles(double reach, const Vec3d* x, SelfCollisionStats* stats);
  // Triangle f's box expanded by `reach` and its cell range; the number of cells, 0 (and an
  // empty range) for a non-finite or exploded triangle.
  int64_t TriangleCells(int32_t f, double reach, const Vec3d* x);
  bool FillBuckets(size_t entries, SelfCollisionStats* stats);
  bool ListCandidates(const Vec3d* x);
  // Resolve's steps: the list reused or rebuilt (with or without the skin), then per listed pair
  // the branch-free rejects and, for survivors, the exact test and correction.
  void UpdateList(double thickness_m, const Vec3d* x, SelfCollisionStats* stats);
  struct PairParams {
    double t, t2, exclusion, friction;  // thickness, its square, rest exclusion (m), friction
  };
  uint32_t NearPair(size_t k, double t2, double r, const Vec3d* x) const;
  // Inlined into the narrow-phase loop: a call per surviving pair measured 2 % of the pass.
  void CrossedBack(int32_t p, const std::array<int32_t, 3>& tri, const Vec3d& w, Vec3d* nrm,
                   double* dist) const;
  [[gnu::always_inline]] bool ResolvePair(size_t k, const PairParams& pp, const double* inv_mass,
                                          Vec3d* x, Vec3d* v, SelfCollisionStats* stats) const;

  const std::vector<Vec3d>& rest_;
  const std::vector<std::array<int32_t, 3>>& faces_;
  const std::vector<uint8_t>& vertex_side_;
  std::vector<uint8_t> face_side_;
  std::vector<std::array<float, 3>> face_rest_centroid_;
  double skin_;
  double cell_;
  double near_rest_m_;
  double inv_cell_;
  uint32_t table_size_;  // a power of two
  uint32_t mask_;
  std::vector<uint32_t> bucket_start_;  // table_size_ + 1
  std::vector<uint32_t> bucket_fill_;   // table_size_
  // The hash entries, grouped by bucket, as a structure of arrays so that a bucket scan tests 8
  // boxes per instruction where the CPU has AVX2: entry e is the box of triangle face_[e]
  // expanded by the reach, box_[k][e] for k = min x, y, z, max x, y, z. Padded by kPad entries, so
  // that a scan may read a whole vector past a bucket's end.
  static constexpr size_t kPad = 16;
  size_t capacity_ = 0;  // entries that fit
  std::array<std::vector<float>, 6> box_;
  std::vector<int32_t> face_;
  // The entries as pass 1 finds them (bucket, face), in fill order, for pass 2.
  std::vector<uint32_t> entry_bucket_;
  std::vector<int32_t> entry_face_;
  Scan scan_ = Scan::kScalar;
  bool batched_rejects_ = true;
  std::vector<std::array<int32_t, 6>> tri_cells_;  // per triangle: cell range min/max (x,y,z)
  std::vector<std::array<float, 6>> tri_box_;      // per triangle: box expanded by the reach
  struct Candidate {
    int32_t vertex;
    int32_t a, b, c;  // the triangle's vertices
  };
  std::vector<Candidate> candidates_;  // preallocated; the first `num_candidates_` are valid
  size_t num_candidates_ = 0;
  std::vector<Vec3d> x_built_;  // positions when the list was built
  double built_thickness_ = 0;
  double built_skin_ = 0;
  int64_t build_overflow_ = 0;  // cells or pairs the current list lacks
  bool built_ = false;
  int passes_since_build_ = 0;
  // Fast motion: a list with a skin would last only a pass or two, and building it costs ~2.5x a
  // list without one, so while the cloth moves fast the list is built without a skin every pass.
  // Every kProbePasses passes the displacement since the last probe decides whether to go back.
  bool fast_ = false;
  std::vector<Vec3d> x_probe_;
  int probe_passes_ = 0;
  const Vec3d* x_start_ = nullptr;  // during Resolve
};

// Closest point to `p` on triangle (a, b, c); returns barycentric weights (u, v, w), u+v+w = 1.
Vec3d ClosestPointBarycentric(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c);

// Vertex pairs closer than `distance_m` in `x` whose rest distance is at least
// `min_rest_distance_m`: the "self-overlap" statistic (pairs that should not touch but do).
int64_t CountCloseVertexPairs(const std::vector<Vec3d>& rest, const std::vector<Vec3d>& x,
                              double distance_m, double min_rest_distance_m);

}  // namespace vrg
