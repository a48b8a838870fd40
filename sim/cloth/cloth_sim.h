// The cloth simulator, MuJoCo style: an immutable SimModel (garment asset + ClothSimOptions +
// derived data) and a mutable, preallocated ClothState; Step(model, hands, state) advances the
// state by one fixed substep. Nothing in Step allocates (Bullet's internals aside).
//
// One substep: hands (pinch detection, fingertip-contact grasp/release, driving the grasped
// nodes) -> Bullet's classic soft-body step (links, bending, table contact, aerodynamics) -> hand
// colliders push nodes out of fingertip/palm spheres -> strain limit -> our self-collision
// proximity pass -> stability guards (NaN, speed clamp, table) -> continuous collisions over the
// whole substep's motion, last, so that nothing moves a node after them. World frame: metres,
// y-up, the table top at options.table_top_m.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "core/hand_pose.h"
#include "core/rigid3.h"
#include "core/status.h"
#include "sim/cloth/continuous_collision.h"
#include "sim/cloth/self_collision.h"
#include "sim/model/cloth_sim_options.h"
#include "sim/model/garment_asset.h"

namespace vrg {

class BulletCloth;

struct SimModel {
  GarmentAsset garment;
  ClothSimOptions options;
  // Derived at compile time.
  std::vector<Vec3d> rest;                    // canonical rest positions (m)
  std::vector<std::array<int32_t, 2>> edges;  // unique mesh edges (structural links)
  std::vector<double> edge_rest_m;            // their rest lengths
  std::vector<int32_t> vertex_face_start;     // CSR: faces of vertex i are
  std::vector<int32_t> vertex_faces;          //   vertex_faces[start[i] .. start[i + 1])
  std::vector<uint8_t> vertex_side;           // SelfCollision::kSide* from the panel labels
  double mean_edge_m = 0;
  double max_edge_m = 0;
};

// Checks the options and that the mesh is simulatable (manifold, no degenerate triangles).
StatusOr<SimModel> CompileSimModel(GarmentAsset garment, const ClothSimOptions& options);

// Where a garment is placed: flat on the table, front up, its canonical box centred at (x, z), the
// lowest layer `clearance_m` above the table top.
Rigid3d FlatOnTable(const SimModel& model, double clearance_m, double x_m = 0, double z_m = 0);
// Hanging in its T-pose (canonical up = world up, front facing +z), lowest point at `bottom_y_m`.
Rigid3d HangingUpright(const SimModel& model, double bottom_y_m);

enum class SimEventType { kGrasp, kRelease };

struct SimEvent {
  int64_t time_ns = 0;
  SimEventType type = SimEventType::kGrasp;
  HandSide hand = HandSide::kRight;
  int32_t vertex = -1;  // primary (closest) grasped vertex
  int32_t count = 0;    // nodes in the patch
};

// Counted, never fatal (MuJoCo's d->warning).
struct SimWarnings {
  int64_t nan_nodes = 0;             // node updates with a non-finite result (node restored)
  int64_t speed_clamps = 0;          // node speeds clamped to max_speed_mps
  int64_t overstretch_substeps = 0;  // substeps where the two-hand guard held the patches back
  int64_t self_collision_overflow = 0;
  int64_t unresolved_collisions = 0;  // continuous-collision pairs left colliding (substep sums)
  int64_t dropped_events = 0;         // events beyond the preallocated capacity (drain them)
};

// Wall time of the last substep's parts (MuJoCo's d->timer), in ns.
struct StepTimer {
  int64_t total_ns = 0;
  int64_t bullet_ns = 0;
  int64_t self_collision_ns = 0;  // the proximity pass
  int64_t ccd_ns = 0;             // continuous collisions
};

// Substep costs over a run (ms): percentiles of the whole substep and medians of its parts.
struct SubstepTiming {
  double total_ms_p50 = 0, total_ms_p95 = 0;
  double bullet_ms_p50 = 0;          // Bullet's own step within the substep
  double self_collision_ms_p50 = 0;  // our proximity pass
  double ccd_ms_p50 = 0;             // continuous collisions
};

// Collects the StepTimer of every substep of a run (not in the step loop: a run's caller).
class StepTimings {
 public:
  void Reserve(size_t substeps);
  void Add(const StepTimer& t);
  SubstepTiming Summary() const;

 private:
  std::vector<double> total_ms_, bullet_ms_, self_collision_ms_, ccd_ms_;
};

struct HandGrasp {
  bool pinching = false;
  int64_t pinch_start_ns = 0;
  int count = 0;                   // grasped nodes; 0 = free
  std::array<int32_t, 8> nodes{};  // closest first
  std::array<Vec3d, 8> offset_in_wrist{};
  Vec3d rest_centroid;  // canonical rest centroid of the patch
  // The pinch as a hinge (ClothSimOptions::grasp_hinge): the patch turns about the thumb-index
  // axis through the pinch point (both in the wrist frame) as the free cloth around it does.
  Vec3d pivot_in_wrist, axis_in_wrist;
  int ring_count = 0;  // free edge neighbours of the patch at the grasp
  std::array<int32_t, 32> ring{};
  std::array<Vec3d, 32> ring_in_wrist{};  // at the grasp, from the pivot, across the axis
  double hinge_angle_rad = 0;             // the patch's turn since the grasp
};

class ClothState {
 public:
  // `model` must outlive the state.
  static StatusOr<std::unique_ptr<ClothState>> Create(const SimModel& model,
                                                      const Rigid3d& world_from_canonical);
  ~ClothState();

  const std::vector<Vec3d>& positions() const { return x_; }   // world (m)
  const std::vector<Vec3d>& velocities() const { return v_; }  // m/s
  int64_t time_ns() const { return time_ns_; }
  int64_t substeps() const { return substeps_; }
  const SimWarnings& warnings() const { return warnings_; }
  const SelfCollisionStats& last_self_collision() const { return last_self_collision_; }
  const ContinuousCollisionStats& last_ccd() const { return last_ccd_; }
  // Tests: every continuous-collision pass also detects without culling and counts what the
  // culling skipped (ContinuousCollision::Params::check_culling), summed over substeps.
  void CheckCulling(bool on) { check_culling_ = on; }
  int64_t culling_misses() const { return culling_misses_; }
  const StepTimer& last_timer() const { return timer_; }
  const Rigid3d& world_from_canonical() const { return world_from_canonical_; }

  // Grasped vertex ids of a hand, closest first; {-1} when it holds nothing (VR-Folding's
  // grip_vertex_id convention). Allocates: call outside the step loop.
  std::vector<int32_t> GripVertexIds(HandSide hand) const;
  const HandGrasp& grasp(HandSide hand) const { return hands_[static_cast<int>(hand)]; }

  // Events since the last ClearEvents (capacity 256; more are counted as dropped).
  const std::vector<SimEvent>& events() const { return events_; }
  void ClearEvents() { events_.clear(); }

 private:
  friend Status Step(const SimModel&, const std::array<HandInput, 2>&, ClothState*);
  ClothState() = default;

  void AddEvent(const SimEvent& e);
  void UpdateHand(const SimModel& m, HandSide side, const HandInput& in, double dt);
  bool TryGrasp(const SimModel& m, HandSide side, const HandInput& in);
  // TryGrasp's steps: the distance from `p` to the cloth's surface (nearby faces only); the free
  // nodes nearest `pinch` into g->nodes (their count; 0: none in reach); the hinge (pivot, axis
  // and the free ring around the patch) in the wrist's frame.
  double SurfaceDistance(const SimModel& m, const Vec3d& p) const;
  int SelectPatch(const SimModel& m, const Vec3d& pinch, HandGrasp* g) const;
  void SetHinge(const SimModel& m, const Rigid3d& wrist_from_world, const Vec3d& pinch,
                const Vec3d& thumb_to_index, HandGrasp* g) const;
  void Release(HandSide side);
  void DriveGrasped(const SimModel& m, const std::array<HandInput, 2>& hands, double dt);
  // Turns a hinged patch (ClothSimOptions::grasp_hinge) as the free cloth around it has turned.
  void UpdateHinge(const Rigid3d& world_from_wrist, HandGrasp* g);
  void PushOutOfHands(const SimModel& m, const std::array<HandInput, 2>& hands);
  void LimitStrain(const SimModel& m);
  void Guard(const SimModel& m);

  const SimModel* model_ = nullptr;
  std::unique_ptr<BulletCloth> bullet_;
  std::unique_ptr<SelfCollision> self_collision_;
  std::unique_ptr<ContinuousCollision> ccd_;
  Rigid3d world_from_canonical_;
  std::vector<Vec3d> x_, v_, last_good_x_;
  std::vector<Vec3d> x_start_;  // positions at the start of the substep (continuous collisions)
  std::vector<double> mass_, inv_mass_;
  std::vector<int8_t> held_by_;  // -1 free, 0 left, 1 right
  std::array<HandGrasp, 2> hands_;
  std::vector<SimEvent> events_;
  SimWarnings warnings_;
  SelfCollisionStats last_self_collision_;
  ContinuousCollisionStats last_ccd_;
  StepTimer timer_;
  bool check_culling_ = false;
  int64_t culling_misses_ = 0;
  int64_t time_ns_ = 0;
  int64_t substeps_ = 0;
};

// Advances `state` by one substep (model.options.substep_s) with the hands at the substep's end
// time. An inactive HandInput is a hand that is not there (it releases what it holds).
Status Step(const SimModel& model, const std::array<HandInput, 2>& hands, ClothState* state);

// Statistics of a state (allocates; for reports and tests, not the step loop).
struct ClothStats {
  double max_speed_mps = 0;
  double mean_speed_mps = 0;
  int64_t below_table_nodes = 0;  // over the table's footprint, more than 2 mm below its top
  double min_height_above_table_m = 0;
  double max_height_above_table_m = 0;
  double max_strain = 0;  // max structural link length / rest length
  double mean_strain = 0;
  int64_t self_overlap_pairs = 0;  // vertex pairs closer than the thickness, >= 2x apart at rest
  int64_t deep_overlap_pairs = 0;  // the same pairs closer than half the thickness
  // Edges that pierce a triangle they do not touch (sim/model/self_intersection.h): exact.
  int64_t intersecting_edges = 0;
  bool nan_detected = false;
};
ClothStats ComputeClothStats(const SimModel& model, const ClothState& state);

}  // namespace vrg
