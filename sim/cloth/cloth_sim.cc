#include "sim/cloth/cloth_sim.h"

#include <algorithm>
#include <cmath>

#include "core/options.h"
#include "core/stats.h"
#include "core/time.h"
#include "sim/cloth/bullet_cloth.h"
#include "sim/garment/mesh_topology.h"
#include "sim/model/self_intersection.h"

namespace vrg {
namespace {

constexpr size_t kEventCapacity = 256;
constexpr double kBelowTableTolerance = 0.002;
// The most a hinged patch turns in one substep (rad; 12 rad/s at 240 Hz): the fit follows the
// cloth, not a jitter of a few nodes.
constexpr double kMaxHingeTurnRad = 0.05;

bool Finite(const Vec3d& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// The thumb and index tips, or false if the hand cannot pinch (inactive or untracked tips).
bool PinchTips(const HandInput& in, Vec3d* thumb, Vec3d* index) {
  if (!in.active || !in.joints[kThumbTip].position_valid || !in.joints[kIndexTip].position_valid ||
      !Finite(in.world_from_wrist.translation)) {
    return false;
  }
  *thumb = in.JointPosition(kThumbTip);
  *index = in.JointPosition(kIndexTip);
  return Finite(*thumb) && Finite(*index);
}

}  // namespace

StatusOr<SimModel> CompileSimModel(GarmentAsset garment, const ClothSimOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  const MeshReport r = AnalyzeMesh(garment.rest_positions, garment.faces);
  if (!r.Manifold() || !r.ConsistentlyOriented() || r.unreferenced_vertices > 0) {
    return Status::InvalidArgument(
        "garment mesh cannot be simulated: it must be manifold, "
        "consistently oriented and use every vertex");
  }
  if (r.min_angle_deg < 1.0) {
    return Status::InvalidArgument("garment mesh cannot be simulated: degenerate triangle " +
                                   std::to_string(r.min_angle_face));
  }
  SimModel m;
  m.options = options;
  m.rest.reserve(garment.rest_positions.size());
  for (const Vec3f& p : garment.rest_positions) m.rest.push_back(ToDouble(p));
  std::vector<std::array<int32_t, 2>> edges;
  for (const auto& f : garment.faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  m.edges = std::move(edges);
  double sum = 0;
  for (const auto& e : m.edges) {
    const double len = Norm(m.rest[e[1]] - m.rest[e[0]]);
    m.edge_rest_m.push_back(len);
    sum += len;
    m.max_edge_m = std::max(m.max_edge_m, len);
  }
  m.mean_edge_m = m.edges.empty() ? 0 : sum / m.edges.size();
  const size_t n = m.rest.size();
  m.vertex_face_start.assign(n + 1, 0);
  for (const auto& f : garment.faces) {
    for (int32_t i : f) ++m.vertex_face_start[i + 1];
  }
  for (size_t i = 0; i < n; ++i) m.vertex_face_start[i + 1] += m.vertex_face_start[i];
  m.vertex_faces.assign(m.vertex_face_start[n], 0);
  std::vector<int32_t> fill(m.vertex_face_start.begin(), m.vertex_face_start.end() - 1);
  for (size_t f = 0; f < garment.faces.size(); ++f) {
    for (int32_t i : garment.faces[f]) m.vertex_faces[fill[i]++] = static_cast<int32_t>(f);
  }
  m.vertex_side.reserve(n);
  for (Panel p : garment.vertex_panel) {
    m.vertex_side.push_back(p == Panel::kFront  ? SelfCollision::kSideFront
                            : p == Panel::kBack ? SelfCollision::kSideBack
                            : p == Panel::kSeam ? SelfCollision::kSideSeam
                                                : SelfCollision::kSideUnknown);
  }
  m.garment = std::move(garment);
  return m;
}

Rigid3d FlatOnTable(const SimModel& m, double clearance_m, double x_m, double z_m) {
  Box3d b;
  for (const Vec3d& p : m.rest) b.Extend(p);
  // Rotation by 180 deg about x: canonical (x, y, z) -> world (x, -y, -z); the front (-y) faces up.
  Rigid3d t;
  t.rotation = Quatd::FromAxisAngle({1, 0, 0}, M_PI);
  const Vec3d c = b.Center();
  t.translation = {x_m - c.x, m.options.table_top_m + clearance_m + b.max.y, z_m + c.z};
  return t;
}

Rigid3d HangingUpright(const SimModel& m, double bottom_y_m) {
  Box3d b;
  for (const Vec3d& p : m.rest) b.Extend(p);
  // Rotation by -90 deg about x: canonical (x, y, z) -> world (x, z, -y); front faces +z.
  Rigid3d t;
  t.rotation = Quatd::FromAxisAngle({1, 0, 0}, -M_PI / 2);
  t.translation = {-b.Center().x, bottom_y_m - b.min.z, 0};
  return t;
}

ClothState::~ClothState() = default;

StatusOr<std::unique_ptr<ClothState>> ClothState::Create(const SimModel& model,
                                                         const Rigid3d& world_from_canonical) {
  std::unique_ptr<ClothState> s(new ClothState());
  s->model_ = &model;
  s->world_from_canonical_ = world_from_canonical;
  const size_t n = model.rest.size();
  s->x_.resize(n);
  for (size_t i = 0; i < n; ++i) s->x_[i] = world_from_canonical * model.rest[i];
  s->v_.assign(n, Vec3d(0, 0, 0));
  s->last_good_x_ = s->x_;
  s->bullet_ = BulletCloth::Create(s->x_, model.garment.faces, model.options);
  if (!s->bullet_ || s->bullet_->num_nodes() != static_cast<int>(n)) {
    return Status::Internal("Bullet did not create one node per garment vertex");
  }
  s->mass_ = s->bullet_->NodeMasses();
  s->inv_mass_.resize(n);
  for (size_t i = 0; i < n; ++i) s->inv_mass_[i] = s->mass_[i] > 0 ? 1.0 / s->mass_[i] : 0.0;
  s->held_by_.assign(n, -1);
  s->events_.reserve(kEventCapacity);
  s->self_collision_ = std::make_unique<SelfCollision>(
      model.rest, model.garment.faces, model.vertex_side, model.mean_edge_m,
      model.options.self_collision_thickness_m, model.options.self_collision_skin_m);
  s->ccd_ = std::make_unique<ContinuousCollision>(model.rest, model.garment.faces, model.edges,
                                                  model.vertex_side);
  s->x_start_ = s->x_;
  return s;
}

std::vector<int32_t> ClothState::GripVertexIds(HandSide hand) const {
  const HandGrasp& g = hands_[static_cast<int>(hand)];
  if (g.count == 0) return {-1};
  return std::vector<int32_t>(g.nodes.begin(), g.nodes.begin() + g.count);
}

void ClothState::AddEvent(const SimEvent& e) {
  if (events_.size() < kEventCapacity) {
    events_.push_back(e);
  } else {
    ++warnings_.dropped_events;
  }
}

double ClothState::SurfaceDistance(const SimModel& m, const Vec3d& p) const {
  const double reach = m.options.contact_distance_m + m.max_edge_m;
  const auto& faces = m.garment.faces;
  double best = INFINITY;
  for (size_t i = 0; i < x_.size(); ++i) {
    if (Norm(x_[i] - p) > reach) continue;
    for (int32_t k = m.vertex_face_start[i]; k < m.vertex_face_start[i + 1]; ++k) {
      const auto& f = faces[m.vertex_faces[k]];
      const Vec3d w = ClosestPointBarycentric(p, x_[f[0]], x_[f[1]], x_[f[2]]);
      best = std::min(best, Norm(p - (x_[f[0]] * w.x + x_[f[1]] * w.y + x_[f[2]] * w.z)));
    }
  }
  return best;
}

int ClothState::SelectPatch(const SimModel& m, const Vec3d& pinch, HandGrasp* g) const {
  const ClothSimOptions& o = m.options;
  std::array<double, 8> dist{};
  int count = 0;
  int32_t nearest = -1;
  double nearest_d = INFINITY;
  for (size_t i = 0; i < x_.size(); ++i) {
    if (held_by_[i] >= 0) continue;
    const double d = Norm(x_[i] - pinch);
    if (d < nearest_d) {
      nearest_d = d;
      nearest = static_cast<int32_t>(i);
    }
    if (d > o.grasp_radius_m) continue;
    // Insertion into the sorted top-k (ties keep index order).
    int pos = count;
    while (pos > 0 && dist[pos - 1] > d) --pos;
    if (pos >= o.max_grasp_nodes) continue;
    const int last = std::min(count, o.max_grasp_nodes - 1);
    for (int k = last; k > pos; --k) {
      dist[k] = dist[k - 1];
      g->nodes[k] = g->nodes[k - 1];
    }
    dist[pos] = d;
    g->nodes[pos] = static_cast<int32_t>(i);
    count = std::min(count + 1, o.max_grasp_nodes);
  }
  if (count > 0) return count;
  if (nearest < 0 || nearest_d > o.contact_distance_m + m.mean_edge_m) return 0;
  g->nodes[0] = nearest;
  return 1;
}

void ClothState::SetHinge(const SimModel& m, const Rigid3d& wrist_from_world, const Vec3d& pinch,
                          const Vec3d& thumb_to_index, HandGrasp* g) const {
  g->pivot_in_wrist = wrist_from_world * pinch;
  Vec3d axis = wrist_from_world.rotation.Rotate(thumb_to_index);
  g->axis_in_wrist = Norm(axis) > 1e-9 ? axis / Norm(axis) : Vec3d(1, 0, 0);
  g->hinge_angle_rad = 0;
  g->ring_count = 0;
  for (int k = 0; k < g->count; ++k) {
    const int32_t i = g->nodes[k];
    for (int32_t f = m.vertex_face_start[i]; f < m.vertex_face_start[i + 1]; ++f) {
      for (const int32_t j : m.garment.faces[m.vertex_faces[f]]) {
        if (held_by_[j] >= 0 || g->ring_count == static_cast<int>(g->ring.size())) continue;
        if (std::find(g->ring.begin(), g->ring.begin() + g->ring_count, j) !=
            g->ring.begin() + g->ring_count)
          continue;
        Vec3d r = wrist_from_world * x_[j] - g->pivot_in_wrist;
        r = r - g->axis_in_wrist * Dot(r, g->axis_in_wrist);
        g->ring[g->ring_count] = j;
        g->ring_in_wrist[g->ring_count] = r;
        ++g->ring_count;
      }
    }
  }
}

bool ClothState::TryGrasp(const SimModel& m, HandSide side, const HandInput& in) {
  const ClothSimOptions& o = m.options;
  Vec3d thumb, index;
  if (!PinchTips(in, &thumb, &index)) return false;
  // Both fingertips must touch the cloth surface (point-triangle distance over the faces around
  // nearby nodes).
  if (SurfaceDistance(m, thumb) > o.contact_distance_m) return false;
  if (SurfaceDistance(m, index) > o.contact_distance_m) return false;

  // The patch: free nodes near the pinch point, closest first, at most max_grasp_nodes.
  const int me = static_cast<int>(side);
  const Vec3d pinch = (thumb + index) * 0.5;
  HandGrasp& g = hands_[me];
  const int count = SelectPatch(m, pinch, &g);
  if (count == 0) return false;
  g.count = count;
  const Rigid3d wrist_from_world = Inverse(in.world_from_wrist);
  Vec3d centroid(0, 0, 0);
  for (int k = 0; k < count; ++k) {
    const int32_t i = g.nodes[k];
    g.offset_in_wrist[k] = wrist_from_world * x_[i];
    held_by_[i] = static_cast<int8_t>(me);
    inv_mass_[i] = 0;
    bullet_->SetNodeMass(i, 0);
    centroid += m.rest[i];
  }
  g.rest_centroid = centroid / count;
  // The hinge: the thumb-index axis through the pinch point, and the free cloth around the patch.
  SetHinge(m, wrist_from_world, pinch, index - thumb, &g);
  AddEvent({time_ns_, SimEventType::kGrasp, side, g.nodes[0], count});
  return true;
}

void ClothState::Release(HandSide side) {
  HandGrasp& g = hands_[static_cast<int>(side)];
  if (g.count == 0) return;
  for (int k = 0; k < g.count; ++k) {
    const int32_t i = g.nodes[k];
    held_by_[i] = -1;
    inv_mass_[i] = mass_[i] > 0 ? 1.0 / mass_[i] : 0.0;
    bullet_->SetNodeMass(i, mass_[i]);
  }
  AddEvent({time_ns_, SimEventType::kRelease, side, g.nodes[0], g.count});
  g.count = 0;
}

void ClothState::UpdateHand(const SimModel& m, HandSide side, const HandInput& in, double dt) {
  HandGrasp& g = hands_[static_cast<int>(side)];
  Vec3d thumb, index;
  if (!PinchTips(in, &thumb, &index)) {
    Release(side);
    g.pinching = false;
    return;
  }
  const double aperture = Norm(thumb - index);
  if (!g.pinching && aperture < m.options.pinch_close_m) {
    g.pinching = true;
    g.pinch_start_ns = time_ns_;
  } else if (g.pinching && aperture > m.options.pinch_open_m) {
    g.pinching = false;
    Release(side);
  }
  if (g.pinching && g.count == 0 &&
      NsToSeconds(time_ns_ - g.pinch_start_ns) <= m.options.grasp_window_s + 0.5 * dt) {
    TryGrasp(m, side, in);
  }
}

void ClothState::UpdateHinge(const Rigid3d& world_from_wrist, HandGrasp* g) {
  // The turn about the axis that best maps the ring's offsets at the grasp onto where the ring is
  // now, both across the axis in the wrist frame (a 2-D Kabsch fit), unwrapped to the turn nearest
  // the last one and rate-limited.
  const Rigid3d wrist_from_world = Inverse(world_from_wrist);
  double sin_sum = 0, cos_sum = 0;
  for (int k = 0; k < g->ring_count; ++k) {
    Vec3d r = wrist_from_world * x_[g->ring[k]] - g->pivot_in_wrist;
    r = r - g->axis_in_wrist * Dot(r, g->axis_in_wrist);
    sin_sum += Dot(Cross(g->ring_in_wrist[k], r), g->axis_in_wrist);
    cos_sum += Dot(g->ring_in_wrist[k], r);
  }
  if (sin_sum == 0 && cos_sum == 0) return;
  double angle = std::atan2(sin_sum, cos_sum);
  angle += 2 * M_PI * std::round((g->hinge_angle_rad - angle) / (2 * M_PI));
  g->hinge_angle_rad += std::clamp(angle - g->hinge_angle_rad, -kMaxHingeTurnRad, kMaxHingeTurnRad);
}

void ClothState::DriveGrasped(const SimModel& m, const std::array<HandInput, 2>& hands, double dt) {
  std::array<std::array<Vec3d, 8>, 2> target;
  std::array<Vec3d, 2> centre{};
  for (int h = 0; h < 2; ++h) {
    HandGrasp& g = hands_[h];
    if (g.count && m.options.grasp_hinge && g.ring_count > 0) {
      UpdateHinge(hands[h].world_from_wrist, &g);
      const Quatd turn = Quatd::FromAxisAngle(g.axis_in_wrist, g.hinge_angle_rad);
      for (int k = 0; k < g.count; ++k) {
        const Vec3d local = g.pivot_in_wrist + turn.Rotate(g.offset_in_wrist[k] - g.pivot_in_wrist);
        target[h][k] = hands[h].world_from_wrist * local;
        centre[h] += target[h][k];
      }
    } else {
      for (int k = 0; k < g.count; ++k) {
        target[h][k] = hands[h].world_from_wrist * g.offset_in_wrist[k];
        centre[h] += target[h][k];
      }
    }
    if (g.count) centre[h] = centre[h] / g.count;
  }
  // Overstretch guard: the two patches may not move further apart than ratio x their rest distance.
  if (hands_[0].count && hands_[1].count) {
    const double rest = Norm(hands_[0].rest_centroid - hands_[1].rest_centroid);
    const Vec3d d = centre[1] - centre[0];
    const double len = Norm(d), limit = m.options.overstretch_ratio * rest;
    if (rest > 0 && len > limit) {
      const Vec3d shift = d * ((len - limit) / (2 * len));
      for (int k = 0; k < hands_[0].count; ++k) target[0][k] += shift;
      for (int k = 0; k < hands_[1].count; ++k) target[1][k] = target[1][k] - shift;
      ++warnings_.overstretch_substeps;
    }
  }
  for (int h = 0; h < 2; ++h) {
    for (int k = 0; k < hands_[h].count; ++k) {
      const int32_t i = hands_[h].nodes[k];
      Vec3d vel = (target[h][k] - x_[i]) / dt;
      const double speed = Norm(vel);
      if (speed > m.options.max_speed_mps) {
        vel = vel * (m.options.max_speed_mps / speed);
        ++warnings_.speed_clamps;
      }
      v_[i] = vel;
    }
  }
}

void ClothState::PushOutOfHands(const SimModel& m, const std::array<HandInput, 2>& hands) {
  struct Sphere {
    Vec3d c;
    double r;
  };
  std::array<Sphere, 12> spheres;
  int n = 0;
  constexpr HandJoint kTips[5] = {kThumbTip, kIndexTip, kMiddleTip, kRingTip, kLittleTip};
  for (int h = 0; h < 2; ++h) {
    const HandInput& in = hands[h];
    if (!in.active) continue;
    if (in.joints[kPalm].position_valid && Finite(in.JointPosition(kPalm))) {
      spheres[n++] = {in.JointPosition(kPalm), m.options.palm_radius_m};
    }
    for (int k = 0; k < 5; ++k) {
      // A grasping hand's thumb and index hold the cloth between them: they do not push it.
      if (hands_[h].count && k < 2) continue;
      if (in.joints[kTips[k]].position_valid && Finite(in.JointPosition(kTips[k]))) {
        spheres[n++] = {in.JointPosition(kTips[k]), m.options.fingertip_radius_m};
      }
    }
  }
  if (n == 0) return;
  for (size_t i = 0; i < x_.size(); ++i) {
    if (held_by_[i] >= 0) continue;
    for (int s = 0; s < n; ++s) {
      const Vec3d d = x_[i] - spheres[s].c;
      const double len2 = Dot(d, d);
      if (len2 >= spheres[s].r * spheres[s].r || len2 < 1e-18) continue;
      const double len = std::sqrt(len2);
      const Vec3d nrm = d / len;
      x_[i] = spheres[s].c + nrm * spheres[s].r;
      const double vn = Dot(v_[i], nrm);
      if (vn < 0) v_[i] = v_[i] - nrm * vn;
    }
  }
}

void ClothState::LimitStrain(const SimModel& m) {
  const ClothSimOptions& o = m.options;
  if (o.strain_limit <= 0) return;
  // Provot-style deformation limit: Gauss-Seidel sweeps that pull the endpoints of every link
  // longer than strain_limit x rest back to that length, split by inverse mass (grasped nodes
  // stay), and remove the separating part of their relative velocity. Bullet alone lets layers
  // pressed onto the table hold links stretched 2-4x: contact friction cancels the link
  // corrections each iteration.
  for (int sweep = 0; sweep < o.strain_limit_sweeps; ++sweep) {
    for (size_t k = 0; k < m.edges.size(); ++k) {
      const int32_t a = m.edges[k][0], b = m.edges[k][1];
      const double wa = inv_mass_[a], wb = inv_mass_[b];
      if (wa + wb <= 0) continue;
      const Vec3d d = x_[b] - x_[a];
      const double len2 = Dot(d, d);
      const double limit = o.strain_limit * m.edge_rest_m[k];
      if (len2 <= limit * limit) continue;
      const double len = std::sqrt(len2);
      const Vec3d dir = d / len;
      const double excess = (len - limit) / (wa + wb);
      x_[a] += dir * (excess * wa);
      x_[b] = x_[b] - dir * (excess * wb);
      const double separating = Dot(v_[b] - v_[a], dir);
      if (separating > 0) {
        const double dv = separating / (wa + wb);
        v_[a] += dir * (dv * wa);
        v_[b] = v_[b] - dir * (dv * wb);
      }
    }
  }
}

void ClothState::Guard(const SimModel& m) {
  const ClothSimOptions& o = m.options;
  for (size_t i = 0; i < x_.size(); ++i) {
    // Our passes (hands, self-collision) must not push nodes into the table: Bullet keeps them
    // above it, we only undo what we did.
    Vec3d& p = x_[i];
    if (p.y < o.table_top_m && p.y > o.table_top_m - o.table_thickness_m / 2 &&
        std::abs(p.x) <= o.table_size_x_m / 2 && std::abs(p.z) <= o.table_size_z_m / 2) {
      p.y = o.table_top_m;
      v_[i].y = std::max(v_[i].y, 0.0);
    }
    if (!Finite(x_[i]) || !Finite(v_[i])) {
      x_[i] = last_good_x_[i];
      v_[i] = {0, 0, 0};
      ++warnings_.nan_nodes;
      continue;
    }
    const double speed = Norm(v_[i]);
    if (speed > m.options.max_speed_mps) {
      v_[i] = v_[i] * (m.options.max_speed_mps / speed);
      ++warnings_.speed_clamps;
    }
    last_good_x_[i] = x_[i];
  }
}

Status Step(const SimModel& model, const std::array<HandInput, 2>& hands, ClothState* s) {
  if (s->model_ != &model) return Status::InvalidArgument("Step: state was made for another model");
  const ClothSimOptions& o = model.options;
  const double dt = o.substep_s;
  const int64_t start_ns = MonotonicNowNs();
  s->time_ns_ = SecondsToNs(static_cast<double>(s->substeps_ + 1) * dt);
  if (o.self_collision_ccd) std::copy(s->x_.begin(), s->x_.end(), s->x_start_.begin());
  for (int h = 0; h < 2; ++h) s->UpdateHand(model, static_cast<HandSide>(h), hands[h], dt);
  s->DriveGrasped(model, hands, dt);
  s->bullet_->SetState(s->x_.data(), s->v_.data());
  const int64_t bullet_start_ns = MonotonicNowNs();
  s->bullet_->Step(dt);
  const int64_t bullet_end_ns = MonotonicNowNs();
  s->bullet_->GetState(s->x_.data(), s->v_.data());
  s->PushOutOfHands(model, hands);
  s->LimitStrain(model);
  int64_t self_ns = 0;
  if (o.self_collision) {
    const int64_t self_start_ns = MonotonicNowNs();
    s->last_self_collision_ = s->self_collision_->Resolve(
        o.self_collision_thickness_m, o.self_collision_rest_exclusion, o.self_collision_friction,
        s->inv_mass_.data(), s->x_.data(), s->v_.data(),
        o.self_collision_ccd ? s->x_start_.data() : nullptr);
    self_ns = MonotonicNowNs() - self_start_ns;
    s->warnings_.self_collision_overflow += s->last_self_collision_.overflow;
  }
  s->Guard(model);
  int64_t ccd_ns = 0;
  if (o.self_collision_ccd) {
    const int64_t ccd_start_ns = MonotonicNowNs();
    ContinuousCollision::Params params;
    params.separation_m = o.self_collision_ccd_separation_m;
    params.check_culling = s->check_culling_;
    s->last_ccd_ = s->ccd_->Resolve(params, s->x_start_.data(), s->inv_mass_.data(),
                                    s->held_by_.data(), dt, s->x_.data(), s->v_.data());
    ccd_ns = MonotonicNowNs() - ccd_start_ns;
    s->warnings_.unresolved_collisions += s->last_ccd_.unresolved;
    s->culling_misses_ += s->last_ccd_.culling_misses;
  }
  ++s->substeps_;
  s->timer_ = {MonotonicNowNs() - start_ns, bullet_end_ns - bullet_start_ns, self_ns, ccd_ns};
  return Status::Ok();
}

void StepTimings::Reserve(size_t substeps) {
  total_ms_.reserve(substeps);
  bullet_ms_.reserve(substeps);
  self_collision_ms_.reserve(substeps);
  ccd_ms_.reserve(substeps);
}

void StepTimings::Add(const StepTimer& t) {
  total_ms_.push_back(static_cast<double>(t.total_ns) * 1e-6);
  bullet_ms_.push_back(static_cast<double>(t.bullet_ns) * 1e-6);
  self_collision_ms_.push_back(static_cast<double>(t.self_collision_ns) * 1e-6);
  ccd_ms_.push_back(static_cast<double>(t.ccd_ns) * 1e-6);
}

SubstepTiming StepTimings::Summary() const {
  return {Percentile(total_ms_, 0.5), Percentile(total_ms_, 0.95), Percentile(bullet_ms_, 0.5),
          Percentile(self_collision_ms_, 0.5), Percentile(ccd_ms_, 0.5)};
}

ClothStats ComputeClothStats(const SimModel& m, const ClothState& s) {
  ClothStats st;
  const ClothSimOptions& o = m.options;
  const auto& x = s.positions();
  const auto& v = s.velocities();
  st.min_height_above_table_m = INFINITY;
  st.max_height_above_table_m = -INFINITY;
  double speed_sum = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!Finite(x[i]) || !Finite(v[i])) {
      st.nan_detected = true;
      continue;
    }
    const double speed = Norm(v[i]);
    st.max_speed_mps = std::max(st.max_speed_mps, speed);
    speed_sum += speed;
    const double h = x[i].y - o.table_top_m;
    st.min_height_above_table_m = std::min(st.min_height_above_table_m, h);
    st.max_height_above_table_m = std::max(st.max_height_above_table_m, h);
    const bool over_table =
        std::abs(x[i].x) <= o.table_size_x_m / 2 && std::abs(x[i].z) <= o.table_size_z_m / 2;
    if (over_table && h < -kBelowTableTolerance) ++st.below_table_nodes;
  }
  st.mean_speed_mps = x.empty() ? 0 : speed_sum / x.size();
  double strain_sum = 0;
  for (size_t e = 0; e < m.edges.size(); ++e) {
    const double strain = Norm(x[m.edges[e][1]] - x[m.edges[e][0]]) / m.edge_rest_m[e];
    st.max_strain = std::max(st.max_strain, strain);
    strain_sum += strain;
  }
  st.mean_strain = m.edges.empty() ? 0 : strain_sum / m.edges.size();
  const double t = o.self_collision_thickness_m;
  st.self_overlap_pairs = CountCloseVertexPairs(m.rest, x, t, 2 * t);
  st.deep_overlap_pairs = CountCloseVertexPairs(m.rest, x, 0.5 * t, 2 * t);
  st.intersecting_edges = CountSelfIntersections(m.garment.faces, x).intersecting_edges;
  st.nan_detected |= s.warnings().nan_nodes > 0;
  return st;
}

}  // namespace vrg
