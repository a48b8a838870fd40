// Continuous self-collision over one substep (Bridson, Fedkiw & Anderson 2002): every vertex and
// triangle, and every pair of edges, that meet anywhere along the straight paths from the
// substep's start positions to its end positions are pushed apart at the end, so that a cloth
// whose start is free of self-intersections stays free of them.
//
// Detection. Broad phase: a hierarchy of the triangles with swept normal cones (NormalConeBvh):
// triangle pairs that one connected patch of normals within 30 degrees holds are skipped, and the
// rest whose swept boxes overlap are visited once each; each yields the pairs of the features it
// represents (Curtis, Tamstorf & Manocha 2008: each vertex and edge belongs to one triangle), less
// those that share a vertex or whose own boxes do not overlap. A pair none of whose vertices moved
// more than kStill is not tested. Narrow phase: the four points are coplanar at the roots in
// [0, 1] of a cubic; its Bernstein coefficients on [0, 1] reject most pairs (one sign, no root);
// the rest have their roots isolated between the derivative's roots and refined by bisection, and
// the pair collides at the earliest root where its points are closer than kContactTolerance.
//
// Response, in the order of the paper: (1) up to `impulse_iterations` Gauss-Seidel sweeps of
// inelastic corrections, each moving a colliding pair's end positions apart along the normal at
// contact until they are `separation_m` apart on the side they started on (inverse-mass
// weighted; grasped nodes, inverse mass 0, do not move) and removing their approaching normal
// velocity; (2) the fail-safe, rigid impact zones: the vertices of the pairs still colliding are
// merged into zones (union-find, zones only grow), and each zone moves as one rigid body with the
// zone's linear and angular momentum over the substep or, if it holds the grasped nodes of one
// pinch, with the rigid motion that fits theirs best (Horn 1987; exact, as a pinch's patch moves
// rigidly with the hand). A zone that holds both pinches cannot follow both: its grasped nodes
// weigh ten nodes each in its momentum and move with it, and each hand drives its nodes back in
// the next substep. A rigid zone cannot collide with itself, so zones grow until nothing collides;
// (3) the last resort keeps what still collides at its start positions, grasped nodes too; the
// start is free of
// intersections, so this ends when nothing collides, and what still does after
// `freeze_iterations` is counted as unresolved. Sweeps after the first test only the pairs with a
// vertex the last response moved.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/rigid3.h"
#include "core/vec.h"
#include "sim/cloth/normal_cone_bvh.h"

namespace vrg {

struct ContinuousCollisionStats {
  int64_t candidates = 0;       // vertex-triangle and edge-edge pairs tested exactly (first sweep)
  int64_t collisions = 0;       // pairs found colliding in the first sweep
  int64_t sweeps = 0;           // detection sweeps run
  int64_t zones = 0;            // rigid impact zones at the end (0: the corrections sufficed)
  int64_t zone_vertices = 0;    // vertices in them
  int64_t frozen_vertices = 0;  // vertices the last resort kept at their start positions
  int64_t unresolved = 0;       // pairs still colliding after the last sweep (warning)
  int64_t safe_patches = 0;     // hierarchy nodes skipped as safe patches (first sweep)
  int64_t culling_misses = 0;   // with Params::check_culling: contacts the culling skipped
};

class ContinuousCollision {
 public:
  // Closer than this (m) at a coplanar instant counts as contact.
  static constexpr double kContactTolerance = 1e-5;
  // A pair none of whose vertices moves more than this (m, per coordinate) in a substep is not
  // tested: its points move less than 2 * kStill relative to each other (5 um: most of a settled
  // garment jitters less), while the proximity pass and the separation keep pairs that are not
  // neighbours millimetres apart.
  static constexpr double kStill = 5e-6;

  // Preallocates for this mesh: its rest pose (which shapes the hierarchy), triangles and unique
  // edges, and the vertices' panel sides (SelfCollision::kSide*; may be empty: the hierarchy then
  // does not separate the sides first). The arrays must outlive this.
  ContinuousCollision(const std::vector<Vec3d>& rest,
                      const std::vector<std::array<int32_t, 3>>& faces,
                      const std::vector<std::array<int32_t, 2>>& edges,
                      const std::vector<uint8_t>& vertex_side = {});

  struct Params {
    double separation_m = 0.001;  // how far apart a corrected pair ends, along its normal
    int impulse_iterations = 4;   // sweeps of corrections before impact zones
    int zone_iterations = 8;      // sweeps of impact zones before the last resort
    int freeze_iterations = 8;    // sweeps of the last resort (what collides stays at its start)
    // After resolving, detect again with no pair culled and count the contacts the culling
    // skipped (tests: the culling is sound on this data if there are none). Doubles the cost.
    bool check_culling = false;
  };

  // Resolves the substep from `x0` (start, assumed free of intersections) to `x1` (end; modified)
  // over `dt_s`; `v` (modified) gets the corrections' velocity changes. `inv_mass` 0 = kinematic;
  // `pinch` (may be null: one) says which pinch (0 or 1) holds a kinematic node.
  ContinuousCollisionStats Resolve(const Params& params, const Vec3d* x0, const double* inv_mass,
                                   const int8_t* pinch, double dt_s, Vec3d* x1, Vec3d* v);

  // One pair's test, for tests: the earliest time in [0, 1] at which point p meets triangle
  // (a, b, c), each moving linearly from *0 to *1; -1 if never.
  static double VertexTriangleTime(const std::array<Vec3d, 4>& x0, const std::array<Vec3d, 4>& x1);
  // ... at which segment (p, q) meets segment (r, s), points in that order.
  static double EdgeEdgeTime(const std::array<Vec3d, 4>& x0, const std::array<Vec3d, 4>& x1);

 private:
  // A contact found by a sweep: four vertices, their weights (the relative position at contact is
  // sum w_k x_k) and the normal at contact, oriented to the side the pair started on.
  struct Contact {
    std::array<int32_t, 4> vertex;
    std::array<double, 4> weight;
    Vec3d normal;
  };
  using FBox = NormalConeBvh::FBox;
  // The broad phase over x0 -> x1: the candidate pairs with an active element into vt_/ee_.
  // `first`: the substep's first sweep (x0 is new, so the whole hierarchy is refitted).
  void ListCandidates(const Vec3d* x0, const Vec3d* x1, bool first,
                      ContinuousCollisionStats* stats);
  void ComputeBoxes(const Vec3d* x0, const Vec3d* x1);
  // The feature pairs of triangle pair (a, b) that a's features start.
  void AddFeaturePairs(int32_t a, int32_t b);
  // Which vertices are active in a sweep: the first, those that moved more than kStill; later
  // ones, those the last response moved. Returns their count.
  size_t MarkActive(const Vec3d* x0, const Vec3d* x1, bool first);
  // The narrow phase over the candidates: the contacts into contacts_; their count.
  size_t Detect(const Vec3d* x0, const Vec3d* x1);
  // Tests the pair of vertices `ids` (p, a, b, c of a vertex and a triangle, or p, q, r, s of two
  // edges) and adds its contact.
  void TestPair(const std::array<int32_t, 4>& ids, bool edge_edge, const Vec3d* x0,
                const Vec3d* x1);
  // Resolve's steps: the first sweep and the corrections' sweeps; one sweep after a response
  // (only pairs with a vertex it moved); both return the contacts found.
  size_t CorrectionSweeps(const Params& params, const Vec3d* x0, const double* inv_mass, Vec3d* x1,
                          Vec3d* v, ContinuousCollisionStats* stats);
  size_t Sweep(const Vec3d* x0, const Vec3d* x1, ContinuousCollisionStats* stats);
  // Params::check_culling: the contacts of x0 -> x1 found with no culling, beyond `found`.
  int64_t CountCullingMisses(const Vec3d* x0, const Vec3d* x1, size_t found);
  // Response steps.
  void ApplyCorrections(const Params& params, const double* inv_mass, Vec3d* x1, Vec3d* v) const;
  void MergeZones();
  void MoveZonesRigidly(const Vec3d* x0, const double* inv_mass, double dt_s, Vec3d* x1, Vec3d* v);
  // The rigid motion of the zone of vertices ids[0 .. n) over the substep, and the pinch it
  // follows (-1: none; its grasped nodes move with it).
  Rigid3d ZoneMotion(const int32_t* ids, size_t n, const Vec3d* x0, const double* inv_mass,
                     const Vec3d* x1, int* leader);
  int PinchOf(int32_t i) const { return pinch_ && pinch_[i] > 0 ? 1 : 0; }
  int32_t Find(int32_t i);

  const std::vector<std::array<int32_t, 3>>& faces_;
  const std::vector<std::array<int32_t, 2>>& edges_;
  NormalConeBvh bvh_;
  // The vertices and edges each triangle represents.
  struct Owned {
    int8_t num_vertices = 0, num_edges = 0;
    std::array<int32_t, 3> vertex{}, edge{};
    std::array<std::array<int32_t, 2>, 3> edge_ends{};
  };
  std::vector<Owned> owned_;
  // Swept boxes of the vertices, triangles and edges, and whether each moved in the sweep.
  std::vector<FBox> vertex_box_, face_box_, edge_box_;
  std::vector<uint8_t> vertex_active_, face_active_, edge_active_;
  std::vector<Vec3d> x_swept_;                   // end positions at the last sweep
  std::vector<std::array<int32_t, 2>> vt_, ee_;  // candidates: (vertex, face), (edge, edge)
  std::vector<Contact> contacts_;
  std::vector<int32_t> zone_parent_;        // union-find over vertices; -1: in no zone
  std::vector<int32_t> zone_members_;       // vertices in a zone, in the order they joined
  std::vector<Vec3d> zone_from_, zone_to_;  // a zone's grasped nodes at the start and the end
  const int8_t* pinch_ = nullptr;           // during Resolve
};

// The rigid motion that maps `from` onto `to` best in the least-squares sense (Horn 1987).
Rigid3d BestRigidMotion(const std::vector<Vec3d>& from, const std::vector<Vec3d>& to);

}  // namespace vrg
