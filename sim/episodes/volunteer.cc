#include "sim/episodes/volunteer.h"

#include <algorithm>
#include <cmath>

#include "core/coroutine.h"
#include "core/options.h"
#include "core/random.h"
#include "core/time.h"
#include "sim/cloth/hand_model.h"

namespace vrg {
namespace {

// How far the hands follow a partner vertex that moves while they carry (m).
constexpr double kMaxFollow = 0.15;

// The highest a swing lifts the grasp points above where they were picked up (m): a long stack
// (the legs of folded trousers) swung higher lands worse.
constexpr double kMaxSwingLift = 0.3;

// The share of a lift-and-lay carry (VolunteerOptions::fold_lift) spent lifting the grasp points
// over the crease; the rest lays them down.
constexpr double kLiftShare = 0.4;

double MinJerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// One bimanual pick-and-place: hand h grasps vertex grasp[h] and lays it down just short of
// partner[h], following the partner's current position while it carries (closed loop: the
// stationary side may shift under the carried layer).
struct PickPlace {
  std::array<int32_t, 2> grasp{};
  std::array<int32_t, 2> partner{};  // stationary vertex at the mirror image of grasp[h]
};

// Where a carried grasp point is during the carry: at `tu` of the carry's time (`u` its minimum-
// jerk progress), from `start` to `end`, with its partner now at `partner`. Along a low parabola
// with `apex` at the top (no swing, no lift), lifted over the crease and laid down (`lift`), or
// swung half a turn about it (`swing`).
Vec3d CarryPoint(const Vec3d& start, const Vec3d& end, const Vec3d& partner, double tu, double u,
                 double apex, double swing, double lift) {
  if (swing == 0 && lift == 0)
    return start + (end - start) * u + Vec3d(0, apex * 4 * u * (1 - u), 0);
  // The crease: half-way between the grasp point and its partner, at the grasp point's height.
  // The grasp point lies r0 out along `dir`, the target r1 across; `sideways` is the target's
  // offset along the crease.
  Vec3d crease = (start + partner) * 0.5;
  crease.y = start.y;
  Vec3d out = start - crease, in = end - crease;
  out.y = 0;
  in.y = 0;
  const double r0 = Norm(out);
  const Vec3d dir = r0 > 1e-9 ? out / r0 : Vec3d(1, 0, 0);
  const double r1 = -Dot(in, dir);  // the target lies across the crease
  const Vec3d sideways = in + dir * r1;
  if (swing == 0) {
    // Lift and lay: a quarter turn (the first kLiftShare of the carry) to lift * r0 above the
    // crease, the radius shrinking with the height so that the layer hangs slack from the hands,
    // then a straight line down onto the target, along which the hanging layer unrolls onto the
    // other half where it lands instead of sliding across it.
    if (tu < kLiftShare) {
      const double v = MinJerk(tu / kLiftShare), th = 0.5 * M_PI * v;
      const double r = r0 * (1 - (1 - lift) * std::sin(th));
      return crease + dir * (r * std::cos(th)) + Vec3d(0, r * std::sin(th), 0) +
             sideways * (kLiftShare * v);
    }
    const double v = MinJerk((tu - kLiftShare) / (1 - kLiftShare));
    const Vec3d top = crease + Vec3d(0, lift * r0, 0) + sideways * kLiftShare;
    const Vec3d down = crease - dir * r1 + sideways + Vec3d(0, end.y - crease.y, 0);
    return top + (down - top) * v;
  }
  // Half a turn about the crease from the grasp point's distance to the target's, `swing` times
  // that distance at the top (at most kMaxSwingLift high); sideways offsets and the height
  // difference are blended in.
  const double th = M_PI * u;
  const double r = (r0 + (r1 - r0) * u) * (1 - (1 - swing) * std::sin(th));
  return crease + dir * (r * std::cos(th)) + sideways * u +
         Vec3d(0, std::min(r, kMaxSwingLift) * std::sin(th) + (end.y - start.y) * u, 0);
}

using PilotScript = Coroutine<PilotTurn>;

// The volunteer's hands, one move at a time: each substep's hands go to the episode loop (a turn
// of the coroutine the script runs in), and the script looks at the cloth again when the loop has
// stepped it. `result` gets the simulated time of the moves.
class Episode {
 public:
  Episode(const SimModel& model, const ClothState& state, EpisodeResult* result,
          double undershoot_m, const PilotScript::Yield& yield)
      : m_(model), s_(&state), r_(result), undershoot_m_(undershoot_m), yield_(yield) {}

  // A task phase that begins before the next substep.
  void Phase(const std::string& name) { phases_.push_back(name); }
  // Ends the episode (after the phases so far).
  Status End() {
    PilotTurn turn;
    turn.phases = std::move(phases_);
    turn.end = true;
    return yield_(std::move(turn));
  }

  Status Settle(double seconds) {
    std::array<HandInput, 2> none{};
    return Run(seconds, [&](double) { return none; });
  }

  // Runs `seconds` with both hands given by `fn(t)` = (pinch points, apertures, active flags).
  struct Pose {
    std::array<Vec3d, 2> pinch;
    std::array<double, 2> aperture{0.07, 0.07};
    std::array<bool, 2> active{true, true};
  };
  template <typename F>
  Status Drive(double seconds, F fn) {
    return Run(seconds, [&](double t) {
      const Pose pose = fn(t);
      std::array<HandInput, 2> hands{};
      for (int h = 0; h < 2; ++h) {
        if (!pose.active[h]) continue;
        Rigid3d wrist;
        wrist.translation = pose.pinch[h] - PinchPointInWrist();
        hands[h] =
            MakeScriptedHand(static_cast<HandSide>(h), wrist, pose.aperture[h], s_->time_ns());
      }
      return hands;
    });
  }

  // Executes the action; returns whether both hands held cloth through the carry. `swing` > 0
  // swings the grasp points about the crease (VolunteerOptions::fold_swing); else `lift` > 0 lifts
  // them over the crease and lays them down (VolunteerOptions::fold_lift); else they are carried
  // along a low parabola.
  StatusOr<bool> Execute(const PickPlace& a, double speed_mps, double swing, double lift) {
    std::array<Vec3d, 2> start;
    for (int h = 0; h < 2; ++h) start[h] = s_->positions()[a.grasp[h]] + Vec3d(0, 0.006, 0);
    // Where hand h lowers the grasp point: 2 cm above the partner's current position, stopped
    // place_undershoot_m short along the carry direction (none by default: docs/EPISODES.md).
    std::array<Vec3d, 2> partner_start;
    for (int h = 0; h < 2; ++h) partner_start[h] = s_->positions()[a.partner[h]];
    auto target = [&](int h) {
      // Following the partner, but at most kMaxFollow from where it was: when the carried layer
      // drags the whole garment along, following it further would run away with it.
      Vec3d moved = s_->positions()[a.partner[h]] - partner_start[h];
      const double moved_len = Norm(moved);
      if (moved_len > kMaxFollow) moved = moved * (kMaxFollow / moved_len);
      const Vec3d place = partner_start[h] + moved + Vec3d(0, 0.02, 0);
      Vec3d carry = place - start[h];
      carry.y = 0;
      const double len = Norm(carry);
      return place -
             (len > 1e-6 ? carry * (std::min(undershoot_m_, 0.25 * len) / len) : Vec3d(0, 0, 0));
    };
    double distance = 0;
    for (int h = 0; h < 2; ++h) distance = std::max(distance, Norm(target(h) - start[h]));
    const double t_descend = 0.5, t_close = 0.2, t_open = 0.2, t_rise = 0.4;
    const double t_carry = std::max(1.0, distance / speed_mps);
    const double apex = 0.05 + 0.25 * distance;
    // Both hands turn so that thumb and index spread along the line through the two grasp points
    // (the garment's edge), so both fingertips come down on cloth.
    Vec3d axis = start[1] - start[0];
    axis.y = 0;
    const double yaw = Norm(axis) > 1e-6 ? std::atan2(-axis.z, axis.x) : 0.0;
    const Quatd turn = Quatd::FromAxisAngle({0, 1, 0}, yaw);
    auto hands_at = [&](const std::array<Vec3d, 2>& pinch, double aperture) {
      return TurnedHands(turn, pinch, aperture);
    };
    // Descend onto the grasp points with the pinch open, then close it.
    VRG_RETURN_IF_ERROR(Run(t_descend, [&](double t) {
      std::array<Vec3d, 2> p;
      for (int h = 0; h < 2; ++h)
        p[h] = start[h] + Vec3d(0, 0.15 * (1 - MinJerk(t / t_descend)), 0);
      return hands_at(p, 0.07);
    }));
    VRG_RETURN_IF_ERROR(Run(
        t_close, [&](double t) { return hands_at(start, 0.07 - 0.06 * MinJerk(t / t_close)); }));
    VRG_RETURN_IF_ERROR(RetryEmptyHands(a, turn, &start));
    bool held = s_->grasp(HandSide::kLeft).count > 0 && s_->grasp(HandSide::kRight).count > 0;
    // Carry along an arc, lower onto the targets.
    VRG_RETURN_IF_ERROR(Run(t_carry, [&](double t) {
      const double u = MinJerk(t / t_carry);
      std::array<Vec3d, 2> p;
      for (int h = 0; h < 2; ++h) {
        p[h] = CarryPoint(start[h], target(h), s_->positions()[a.partner[h]], t / t_carry, u, apex,
                          swing, lift);
      }
      held &= s_->grasp(HandSide::kLeft).count > 0 && s_->grasp(HandSide::kRight).count > 0;
      return hands_at(p, 0.01);
    }));
    const std::array<Vec3d, 2> placed = {target(0), target(1)};
    VRG_RETURN_IF_ERROR(
        Run(t_open, [&](double t) { return hands_at(placed, 0.01 + 0.06 * MinJerk(t / t_open)); }));
    VRG_RETURN_IF_ERROR(Run(t_rise, [&](double t) {
      std::array<Vec3d, 2> p;
      for (int h = 0; h < 2; ++h) p[h] = placed[h] + Vec3d(0, 0.15 * MinJerk(t / t_rise), 0);
      return hands_at(p, 0.07);
    }));
    return held;
  }

  // Hands at the pinch points, both turned by `turn` about +y.
  std::array<HandInput, 2> TurnedHands(const Quatd& turn, const std::array<Vec3d, 2>& pinch,
                                       double aperture) const {
    std::array<HandInput, 2> hands;
    for (int h = 0; h < 2; ++h) {
      Rigid3d wrist;
      wrist.rotation = turn;
      wrist.translation = pinch[h] - turn.Rotate(PinchPointInWrist());
      hands[h] = MakeScriptedHand(static_cast<HandSide>(h), wrist, aperture, s_->time_ns());
    }
    return hands;
  }

  // A hand that came up empty reopens a little narrower, comes down onto where its grasp point is
  // now, and pinches again (once); the other hand keeps holding. `start` gets the new grasp
  // points.
  Status RetryEmptyHands(const PickPlace& a, const Quatd& turn, std::array<Vec3d, 2>* start) {
    const bool empty[2] = {s_->grasp(HandSide::kLeft).count == 0,
                           s_->grasp(HandSide::kRight).count == 0};
    if (empty[0] || empty[1]) {
      std::array<Vec3d, 2> retry = *start;
      for (int h = 0; h < 2; ++h) {
        if (empty[h]) retry[h] = s_->positions()[a.grasp[h]] + Vec3d(0, 0.003, 0);
      }
      const double t_retry = 0.4;
      VRG_RETURN_IF_ERROR(Run(t_retry, [&](double t) {
        const double u = t / t_retry;
        std::array<Vec3d, 2> p = *start;
        std::array<double, 2> aperture = {0.01, 0.01};
        for (int h = 0; h < 2; ++h) {
          if (!empty[h]) continue;
          p[h] = (*start)[h] + (retry[h] - (*start)[h]) * MinJerk(std::min(1.0, 2 * u));
          aperture[h] = u < 0.5 ? 0.05 : 0.05 - 0.04 * MinJerk(2 * u - 1);
        }
        std::array<HandInput, 2> left = TurnedHands(turn, p, aperture[0]),
                                 right = TurnedHands(turn, p, aperture[1]);
        return std::array<HandInput, 2>{left[0], right[1]};
      }));
      for (int h = 0; h < 2; ++h) {
        if (empty[h]) (*start)[h] = retry[h];
      }
    }
    return Status::Ok();
  }

 private:
  template <typename F>
  Status Run(double seconds, F hands_at_time) {
    const int64_t n = std::max<int64_t>(1, std::llround(seconds / m_.options.substep_s));
    for (int64_t k = 0; k < n; ++k) {
      PilotTurn turn;
      turn.hands = hands_at_time((k + 1) * m_.options.substep_s);
      turn.phases = std::move(phases_);
      phases_.clear();
      VRG_RETURN_IF_ERROR(yield_(std::move(turn)));
    }
    r_->sim_s += static_cast<double>(n) * m_.options.substep_s;
    return Status::Ok();
  }

  const SimModel& m_;
  const ClothState* s_;
  EpisodeResult* r_;
  double undershoot_m_;
  const PilotScript::Yield& yield_;
  std::vector<std::string> phases_;
};

// Where along the fold line the two hands take the moving side (PlanFold), as fractions of its
// extent along the line.
struct GraspAlong {
  // How far apart the two hands are, centred, each jittered by up to 10 %; 0: the episode's
  // (FoldGraspSpread).
  double spread = 0;
  // > 0: the extent is that of the moving side's far part, its vertices at least this fraction of
  // its depth from the line (a sleeve's cuff), instead of the whole side's.
  double far_band = 0;
  // > 0: the hand nearer the hem (the pattern's lowest z) takes the side this fraction of the
  // extent up from it, jittered by up to 5 %, instead of where `spread` puts it. For a fold along
  // z planned in the pattern plane (a single layer's left-right fold).
  double hem = 0;
};

struct FoldRule {
  std::string name;
  FoldLine line;
  GraspAlong along;
};

// Long-sleeved Tshirts: the sleeves' fold lines, as a multiple of the body's half width. With the
// sleeves taken by their cuffs' corners, 1.075 leaves as many episodes within 3 cm as 1.1 does and
// 5 more of 53 long-sleeved ones at coverage <= 0.35.
constexpr double kSleeveFoldLine = 1.075;

// A sleeve is taken by the two corners of its cuff: its far fifth's extent, 0.8 apart. Spread over
// the whole sleeve's extent along the line (wider at the shoulder than at the cuff, and sloping
// down), both hands can land on the cuff's lower corner, 3-5 cm apart, and the sleeve turns and
// overshoots by 4-5 cm.
constexpr GraspAlong kSleeveGrasp{0.8, 0.8, 0};

// A Tshirt folded left-right is taken near the hem's corner (the lower hand 10-20 % of the side's
// extent up from the hem, not 15-35 %): taken 0.19 m or more up, 6 of 16 such folds miss by 3-5
// cm, placed 2-4 cm off.
constexpr double kTshirtHemGrasp = 0.15;

// The category's fold sequence in the pattern plane (canonical x, z), each fold's moving side
// drawn: either side of the left-right line, and for the up-down line the half with the long
// straight edge in `wide_edge_share` of episodes (VolunteerOptions::fold_wide_edge_share). The
// moving side of a line is to the left of its direction.
std::vector<FoldRule> FoldRules(const SimModel& m, double wide_edge_share, Rng* rng) {
  Box3d b;
  for (const Vec3d& p : m.rest) b.Extend(p);
  const double zmid = 0.5 * (b.min.z + b.max.z);
  const bool lr_flip = rng->Bernoulli(0.5);
  // The long straight edge is the bottom one (the hem) but for Trousers (the waistband, on top).
  // One draw whichever half is wide, so that a share of 0.5 is a plain coin flip in every category.
  const bool hem_is_wide = m.garment.category != Category::kTrousers;
  const bool bottom_up = rng->Bernoulli(hem_is_wide ? wide_edge_share : 1 - wide_edge_share);
  // Left-right about x = 0: direction -z moves x > 0 (wearer's left); +z moves x < 0.
  FoldRule lr{"left-right", {{0, 0}, {0, lr_flip ? 1.0 : -1.0}}, {}};
  if (m.garment.category == Category::kTshirt) lr.along.hem = kTshirtHemGrasp;
  // Up-down about z = zmid: direction +x moves z > zmid (top down); -x moves the bottom up.
  const FoldRule ud{"up-down", {{0, zmid}, {bottom_up ? -1.0 : 1.0, 0}}, {}};
  const auto& params = m.garment.params;
  const bool long_sleeves = m.garment.category == Category::kTshirt &&
                            params.count("long_sleeve") && params.at("long_sleeve") == 1;
  if (!long_sleeves) return {lr, ud};
  // Each sleeve folds about a line just outside the body's side (at 0.85 of the half width the
  // sleeve, longer than the body is wide, is carried across the chest by its cuff and lands 7 cm
  // off).
  const double hw = params.at("half_width");
  const double line_x = kSleeveFoldLine * hw;
  std::vector<FoldRule> rules = {
      {"left sleeve", {{line_x, 0}, {0, -1}}, kSleeveGrasp},
      {"right sleeve", {{-line_x, 0}, {0, 1}}, kSleeveGrasp},
  };
  if (lr_flip) std::swap(rules[0], rules[1]);
  rules.push_back({"trunk", ud.line, {}});
  return rules;
}

// Signed distance of vertex i from the fold line in the pattern (m); > 0 on the moving side.
double SideOf(const SimModel& m, const FoldLine& line, size_t i) {
  return line.Side(Vec2d(m.rest[i].x, m.rest[i].z));
}

// A folded stack's far edge is looked for this close to a hand's point along the fold line (in
// mean edge lengths).
constexpr double kEdgeBand = 2;
// The most a stack's narrowing moves its grasp points in from its far edge (fraction of its depth).
constexpr double kMaxTaperInset = 0.16;

// Grasp vertices for a fold: top-exposed vertices on the moving side near its far edge (a single
// layer 4-12 % of its depth in from it, jittered by the seed; a stack `stack_inset` in, by default
// on the edge, or further in where it narrows away from the crease, by `taper`), placed along the
// line by `along` (by default at about 25 % and 75 % of the moving side's extent, jittered too),
// of those that meet a vertex of their own panel by the fold rule (MakeFoldPairs: not a Top's hem
// corner, whose mirror image falls into the armhole); partners: those vertices, on the grasp
// point's own layer, right whether or not another layer covers them now. Planned in the pattern
// plane, or, for a folded stack (`in_world`), in the world, about where the fold line lies now
// (the current positions of the vertices on the pattern's fold line). The top-exposed vertices
// nearest the grasp points' mirror images in the world would not do as partners: on a stack that
// can be a vertex of another layer, or, where the image falls off the garment, a seam vertex 5-11
// cm from where the grasp point belongs.
// Whether vertex i is on the line's moving side.
bool Moves(const SimModel& m, const FoldLine& line, size_t i) { return SideOf(m, line, i) > 0; }

// The fold's frame in the table plane: each vertex's position (now, or in the pattern), and the
// line as a point `c`, its direction `dw` and its normal `nw` towards the moving side. In the
// world, the centroid and principal direction of the line's vertices now.
struct FoldFrame {
  std::vector<Vec2d> at;
  Vec2d c, dw, nw;
};

FoldFrame FoldFrameOf(const SimModel& m, const std::vector<Vec3d>& x, const FoldLine& line,
                      bool in_world) {
  FoldFrame f;
  f.at.resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    f.at[i] = in_world ? Vec2d(x[i].x, x[i].z) : Vec2d(m.rest[i].x, m.rest[i].z);
  }
  f.c = line.point;
  f.dw = line.direction / Norm(line.direction);
  f.nw = Vec2d(-f.dw.y, f.dw.x);
  if (!in_world) return f;
  auto on_line = [&](size_t i) { return std::abs(SideOf(m, line, i)) < 0.75 * m.mean_edge_m; };
  Vec2d sum(0, 0), moving(0, 0);
  int n_line = 0, n_moving = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (on_line(i)) {
      sum = sum + f.at[i];
      ++n_line;
    }
    if (Moves(m, line, i)) {
      moving = moving + f.at[i];
      ++n_moving;
    }
  }
  f.c = sum / std::max(n_line, 1);
  double sxx = 0, sxz = 0, szz = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!on_line(i)) continue;
    const Vec2d q = f.at[i] - f.c;
    sxx += q.x * q.x;
    sxz += q.x * q.y;
    szz += q.y * q.y;
  }
  const double angle = 0.5 * std::atan2(2 * sxz, sxx - szz);
  f.dw = Vec2d(std::cos(angle), std::sin(angle));
  f.nw = Vec2d(-f.dw.y, f.dw.x);
  if (Dot(moving / std::max(n_moving, 1) - f.c, f.nw) < 0) f.nw = f.nw * -1.0;
  return f;
}

// The moving side's depth from the line (`far`) and its extent along it (`umin`, `umax`; with a
// far band, the extent of that band only).
struct MovingExtent {
  double far = 0, umin = INFINITY, umax = -INFINITY;
};

MovingExtent MovingExtentOf(const SimModel& m, const FoldLine& line, const FoldFrame& f,
                            const GraspAlong& along) {
  MovingExtent e;
  const size_t n = f.at.size();
  for (size_t i = 0; i < n; ++i) {
    if (!Moves(m, line, i)) continue;
    const Vec2d q = f.at[i] - f.c;
    e.far = std::max(e.far, Dot(q, f.nw));
    e.umin = std::min(e.umin, Dot(q, f.dw));
    e.umax = std::max(e.umax, Dot(q, f.dw));
  }
  if (along.far_band <= 0) return e;
  double u0 = INFINITY, u1 = -INFINITY;
  for (size_t i = 0; i < n; ++i) {
    if (!Moves(m, line, i)) continue;
    const Vec2d q = f.at[i] - f.c;
    if (Dot(q, f.nw) < along.far_band * e.far) continue;
    u0 = std::min(u0, Dot(q, f.dw));
    u1 = std::max(u1, Dot(q, f.dw));
  }
  if (u1 > u0) {
    e.umin = u0;
    e.umax = u1;
  }
  return e;
}

// A stack narrowing away from its crease is taken on its wide part: its width along the line in
// the far fifth of its depth against that in the near fifth sets the inset (at least
// `stack_inset`, at most kMaxTaperInset).
double TaperedInset(const SimModel& m, const FoldLine& line, const FoldFrame& f, double far,
                    double stack_inset, double taper) {
  double near0 = INFINITY, near1 = -INFINITY, far0 = INFINITY, far1 = -INFINITY;
  for (size_t i = 0; i < f.at.size(); ++i) {
    if (!Moves(m, line, i)) continue;
    const Vec2d q = f.at[i] - f.c;
    const double depth = Dot(q, f.nw), u = Dot(q, f.dw);
    if (depth < 0.2 * far) {
      near0 = std::min(near0, u);
      near1 = std::max(near1, u);
    } else if (depth > 0.8 * far) {
      far0 = std::min(far0, u);
      far1 = std::max(far1, u);
    }
  }
  if (near1 > near0 && far1 >= far0) {
    const double narrowing = 1 - (far1 - far0) / (near1 - near0);
    stack_inset = std::max(stack_inset, std::min(kMaxTaperInset, taper * narrowing));
  }
  return stack_inset;
}

// A stack is taken by its far edge where the hand reaches down (within kEdgeBand of `u_goal`),
// not at its farthest point, which may lie elsewhere along the line (a Top's straps); 0 when no
// top-exposed moving vertex is there.
double FarEdgeAt(const SimModel& m, const FoldLine& line, const FoldFrame& f,
                 const std::vector<bool>& top, double u_goal) {
  double edge = 0;
  for (size_t i = 0; i < f.at.size(); ++i) {
    if (!top[i] || !Moves(m, line, i)) continue;
    const Vec2d q = f.at[i] - f.c;
    if (std::abs(Dot(q, f.dw) - u_goal) < kEdgeBand * m.mean_edge_m) {
      edge = std::max(edge, Dot(q, f.nw));
    }
  }
  return edge;
}

PickPlace PlanFold(const SimModel& m, const ClothState& s, const FoldLine& line, bool in_world,
                   double stack_inset, double taper, const GraspAlong& along, Rng* rng) {
  const std::vector<Vec3d>& x = s.positions();
  const std::vector<bool> top = TopExposedVertices(x);
  const FoldFrame f = FoldFrameOf(m, x, line, in_world);
  const MovingExtent e = MovingExtentOf(m, line, f, along);
  if (in_world && taper > 0) stack_inset = TaperedInset(m, line, f, e.far, stack_inset, taper);
  // Grasp candidates: top-exposed moving vertices that meet a partner (a seam vertex, on both
  // panels' lists, keeps the front's).
  std::vector<int32_t> partner_of(x.size(), -1);
  for (Panel panel : {Panel::kBack, Panel::kFront}) {
    for (const auto& pair : MakeFoldPairs(m, line, panel).pairs) partner_of[pair[0]] = pair[1];
  }
  PickPlace a;
  for (int h = 0; h < 2; ++h) {
    const double centre = h == 0 ? 0.5 - along.spread / 2 : 0.5 + along.spread / 2;
    const double jitter = rng->Uniform(-0.1, 0.1);
    double frac = centre + jitter;
    // The hand whose end of the extent is the hem's: u runs along dw, +z or -z.
    if (along.hem > 0 && h == (f.dw.y > 0 ? 0 : 1)) {
      frac = (h == 0 ? along.hem : 1 - along.hem) + 0.5 * jitter;
    }
    const double u_goal = e.umin + frac * (e.umax - e.umin);
    // Drawn for a stack too, so that the draws after it are those of a single layer's fold.
    const double side_jitter = rng->Uniform(0.88, 0.96);
    double side_goal = e.far * side_jitter;
    if (in_world) {
      const double edge = FarEdgeAt(m, line, f, top, u_goal);
      side_goal = (edge > 0 ? edge : e.far) * (1 - stack_inset);
    }
    int32_t best = -1;
    double best_d = INFINITY;
    for (size_t i = 0; i < x.size(); ++i) {
      if (!top[i] || !Moves(m, line, i) || partner_of[i] < 0) continue;
      const Vec2d q = f.at[i] - f.c;
      const double dist = std::hypot(Dot(q, f.dw) - u_goal, Dot(q, f.nw) - side_goal);
      if (dist < best_d) {
        best_d = dist;
        best = static_cast<int32_t>(i);
      }
    }
    a.grasp[h] = best < 0 ? 0 : best;
    a.partner[h] = best < 0 ? 0 : partner_of[best];
  }
  // The hand with the smaller x takes the left-most point (hands do not cross).
  if (s.positions()[a.grasp[0]].x > s.positions()[a.grasp[1]].x) {
    std::swap(a.grasp[0], a.grasp[1]);
    std::swap(a.partner[0], a.partner[1]);
  }
  return a;
}

// The vertex nearest to a point of the pattern plane (canonical x, z), of those in `among` if
// given.
int32_t NearestInPattern(const SimModel& m, const Vec2d& goal,
                         const std::vector<bool>* among = nullptr) {
  int32_t best = 0;
  double best_d = INFINITY;
  for (size_t i = 0; i < m.rest.size(); ++i) {
    if (among && !(*among)[i]) continue;
    const double d = std::hypot(m.rest[i].x - goal.x, m.rest[i].z - goal.y);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int32_t>(i);
    }
  }
  return best;
}

constexpr double kFlatCoverage = 0.9;
// Flings before the garment is tidied; a garment still short of kFlatCoverage after that gets up to
// kMaxFlings in all, each followed by a tidy.
constexpr int kFirstFlings = 3;
constexpr int kMaxFlings = 5;
constexpr int kMaxTidies = 4;
// A vertex this far (m, horizontally) from where the spread garment would have it is worth a move.
constexpr double kTidyMinError = 0.04;
// Below this coverage the garment is crumpled or folded in half, not just a flap or two over.
constexpr double kTidyMinCoverage = 0.7;

// While the garment lies nearly flat (coverage in [kTidyMinCoverage, kFlatCoverage)): pick the
// top-exposed vertex farthest from where it would lie if the garment were spread flat where it lies
// (FlatGoalInPlace; usually the tip of a flap folded over, e.g. a sleeve or a corner) and lay it
// there with one hand, along a high arc, as a person smooths out a garment; up to kMaxTidies
// moves. `moves` counts the moves of the episode (for phase and key frame names).
Status Tidy(const SimModel& m, const ClothState& s, Episode* e, EpisodeResult* r, int* moves) {
  using Pose = Episode::Pose;
  const double top_y = m.options.table_top_m;
  std::vector<int32_t> tried;
  for (int k = 0; k < kMaxTidies; ++k) {
    const double coverage = Coverage(m, s.positions());
    if (coverage >= kFlatCoverage || coverage < kTidyMinCoverage) break;
    const std::vector<Vec3d> goal = FlatGoalInPlace(m, s.positions());
    const std::vector<bool> top = TopExposedVertices(s.positions());
    int32_t pick = -1;
    double worst = kTidyMinError;
    for (size_t i = 0; i < goal.size(); ++i) {
      if (!top[i] || std::count(tried.begin(), tried.end(), static_cast<int32_t>(i))) continue;
      const Vec3d& p = s.positions()[i];
      const double err = std::hypot(p.x - goal[i].x, p.z - goal[i].z);
      if (err > worst) {
        worst = err;
        pick = static_cast<int32_t>(i);
      }
    }
    if (pick < 0) break;
    tried.push_back(pick);
    const std::string name = "tidy " + std::to_string(++*moves);
    e->Phase(name);
    const Vec3d from = s.positions()[pick] + Vec3d(0, 0.006, 0);
    const Vec3d to(goal[pick].x, std::max(from.y, top_y + 0.01), goal[pick].z);
    // The hand on the side of the point does it; the other is not tracked meanwhile.
    double centre_x = 0;
    for (const Vec3d& p : s.positions()) centre_x += p.x / static_cast<double>(goal.size());
    const int h = from.x < centre_x ? 0 : 1;
    auto pose = [&](const Vec3d& pinch, double aperture) {
      Pose p;
      p.pinch[h] = pinch;
      p.aperture[h] = aperture;
      p.active[1 - h] = false;
      return p;
    };
    VRG_RETURN_IF_ERROR(e->Drive(0.5, [&](double t) {
      return pose(from + Vec3d(0, 0.12 * (1 - MinJerk(t / 0.5)), 0), 0.07);
    }));
    VRG_RETURN_IF_ERROR(
        e->Drive(0.2, [&](double t) { return pose(from, 0.07 - 0.06 * MinJerk(t / 0.2)); }));
    if (s.grasp(static_cast<HandSide>(h)).count == 0) {
      // Nothing held (often a flap standing up, which the fingertips have pressed down): rise,
      // and try the next point.
      VRG_RETURN_IF_ERROR(e->Drive(
          0.3, [&](double t) { return pose(from + Vec3d(0, 0.12 * MinJerk(t / 0.3), 0), 0.07); }));
      VRG_RETURN_IF_ERROR(e->Settle(0.5));
      r->key_frame_names.push_back("after " + name + " (pressed)");
      r->key_frames.push_back(s.positions());
      continue;
    }
    const double distance = Norm(to - from);
    const double t_carry = std::max(0.8, distance / 0.4);
    const double apex = 0.05 + 0.5 * distance;  // high: the flap peels off, it is not dragged
    VRG_RETURN_IF_ERROR(e->Drive(t_carry, [&](double t) {
      const double u = MinJerk(t / t_carry);
      return pose(from + (to - from) * u + Vec3d(0, apex * 4 * u * (1 - u), 0), 0.01);
    }));
    VRG_RETURN_IF_ERROR(
        e->Drive(0.2, [&](double t) { return pose(to, 0.01 + 0.06 * MinJerk(t / 0.2)); }));
    VRG_RETURN_IF_ERROR(e->Drive(
        0.3, [&](double t) { return pose(to + Vec3d(0, 0.15 * MinJerk(t / 0.3), 0), 0.07); }));
    VRG_RETURN_IF_ERROR(e->Settle(0.5));
    r->key_frame_names.push_back("after " + name);
    r->key_frames.push_back(s.positions());
  }
  return Status::Ok();
}

// How far apart along the far edge a fold's two grasp points lie (VolunteerOptions).
double FoldGraspSpread(const VolunteerOptions& o) {
  if (o.fold_grasp_spread > 0) return o.fold_grasp_spread;
  return o.garment.category == Category::kTrousers ? 0.8 : 0.5;
}

// The fraction of their rest distance that a fling stretches its two points to.
double FlingStretch(const VolunteerOptions& o) {
  if (o.fling_stretch > 0) return o.fling_stretch;
  const Category c = o.garment.category;
  return c == Category::kTop || c == Category::kSkirt ? 0.9 : 1.0;
}

// Flattening (paper Sec. 3.2): grasp a point (random the first time, recorded in the events), lift
// the garment into the air, grasp a second point with the other hand (the lowest point of the
// hanging garment the first time), stretch, fling forward and lay it down backwards (the first
// time always, however the garment landed: the paper's protocol); later attempts
// grasp the vertices nearest two corners of the pattern's box (10 % in from each side; the first
// hand a top-exposed one), at the top edge or the hem by category; repeat until the coverage
// target (0.9) or the attempt limit: 3 flings, then a tidy, then up to 2 more flings each followed
// by a tidy.
// A hand that came up empty reopens over where its vertex is now and pinches again (twice at
// most): a one-handed or empty fling drags the garment instead of spreading it.
Status RetryPinch(const ClothState& s, Episode* e, int hand, int32_t vertex, Vec3d from,
                  const Vec3d& other, bool other_active) {
  using Pose = Episode::Pose;
  for (int k = 0; k < 2 && s.grasp(static_cast<HandSide>(hand)).count == 0; ++k) {
    VRG_RETURN_IF_ERROR(e->Drive(0.4, [&](double t) {
      Pose p;
      const Vec3d to = s.positions()[vertex] + Vec3d(0, 0.003, 0);
      const double u = t / 0.4;
      p.pinch[hand] = from + (to - from) * MinJerk(std::min(1.0, 2 * u));
      p.pinch[1 - hand] = other;
      p.aperture[hand] = u < 0.5 ? 0.05 : 0.05 - 0.04 * MinJerk(2 * u - 1);
      p.aperture[1 - hand] = 0.01;
      p.active[1 - hand] = other_active;
      return p;
    }));
    from = s.positions()[vertex] + Vec3d(0, 0.003, 0);
  }
  return Status::Ok();
}

// The fling's first grasp point: a random top-exposed vertex at the first attempt; later the hand
// can only pinch what lies on top (a corner under another layer would give it that layer
// instead), so it takes the top-exposed vertex nearest the pattern's first corner.
int32_t FirstFlingVertex(const SimModel& m, const ClothState& s, const Box3d& pattern,
                         double corner_z, int attempt, Rng* rng) {
  const std::vector<bool> top = TopExposedVertices(s.positions());
  if (attempt == 0) {
    std::vector<int32_t> candidates;
    for (size_t i = 0; i < top.size(); ++i) {
      if (top[i]) candidates.push_back(static_cast<int32_t>(i));
    }
    return candidates.empty() ? 0 : candidates[rng->UniformInt(candidates.size())];
  }
  return NearestInPattern(m, {pattern.min.x + 0.1 * pattern.Size().x, corner_z}, &top);
}

// The right hand (1) comes down on `a`, pinches (again if it came up empty) and lifts it to
// `lifted`; the left hand waits at `rest`.
Status PickUpFirst(const ClothState& s, Episode* e, int32_t a, const Vec3d& lifted,
                   const Vec3d& rest) {
  using Pose = Episode::Pose;
  const Vec3d pa = s.positions()[a] + Vec3d(0, 0.006, 0);
  VRG_RETURN_IF_ERROR(e->Drive(0.5, [&](double t) {
    Pose p;
    p.pinch = {rest, pa + Vec3d(0, 0.15 * (1 - MinJerk(t / 0.5)), 0)};
    p.active = {false, true};
    return p;
  }));
  VRG_RETURN_IF_ERROR(e->Drive(0.2, [&](double t) {
    Pose p;
    p.pinch = {rest, pa};
    p.aperture = {0.07, 0.07 - 0.06 * MinJerk(t / 0.2)};
    p.active = {false, true};
    return p;
  }));
  VRG_RETURN_IF_ERROR(RetryPinch(s, e, 1, a, pa, rest, false));
  const Vec3d pa_held = s.positions()[a] + Vec3d(0, 0.003, 0);
  return e->Drive(1.2, [&](double t) {
    Pose p;
    p.pinch = {rest, pa_held + (lifted - pa_held) * MinJerk(t / 1.0)};
    p.aperture = {0.07, 0.01};
    p.active = {false, true};
    return p;
  });
}

// The second grasp point: the lowest point of the hanging garment (not held) at the first
// attempt, then the pattern's other corner.
int32_t SecondFlingVertex(const SimModel& m, const ClothState& s, const Box3d& pattern,
                          double corner_z, int attempt) {
  if (attempt != 0) return NearestInPattern(m, {pattern.max.x - 0.1 * pattern.Size().x, corner_z});
  int32_t b = -1;
  double low = INFINITY;
  const HandGrasp& held = s.grasp(HandSide::kRight);
  for (size_t i = 0; i < s.positions().size(); ++i) {
    if (s.positions()[i].y < low && std::count(held.nodes.begin(), held.nodes.begin() + held.count,
                                               static_cast<int32_t>(i)) == 0) {
      low = s.positions()[i].y;
      b = static_cast<int32_t>(i);
    }
  }
  return b;
}

// The left hand reaches `b` (following it while approaching) and pinches (again if it came up
// empty); returns where it holds it.
StatusOr<Vec3d> TakeSecond(const ClothState& s, Episode* e, int32_t b, const Vec3d& lifted,
                           double top_y) {
  using Pose = Episode::Pose;
  const Vec3d left_start(-0.3, top_y + 0.5, 0.1);
  VRG_RETURN_IF_ERROR(e->Drive(0.8, [&](double t) {
    Pose p;
    const Vec3d goal = s.positions()[b];
    p.pinch = {left_start + (goal - left_start) * MinJerk(t / 0.8), lifted};
    p.aperture = {0.07, 0.01};
    return p;
  }));
  Vec3d pb = s.positions()[b];
  VRG_RETURN_IF_ERROR(e->Drive(0.2, [&](double t) {
    Pose p;
    p.pinch = {pb, lifted};
    p.aperture = {0.07 - 0.06 * MinJerk(t / 0.2), 0.01};
    return p;
  }));
  if (s.grasp(HandSide::kLeft).count == 0) {
    VRG_RETURN_IF_ERROR(RetryPinch(s, e, 0, b, pb, lifted, true));
    pb = s.positions()[b] + Vec3d(0, 0.003, 0);
  }
  return pb;
}

// Stretches the two held points apart (`span` m) at `stretch_h` above the table, then flings:
// forward and up, then back and down onto the table at `lay_speed_mps`, and lets go.
Status StretchAndFling(Episode* e, const Vec3d& left_from, const Vec3d& right_from, double span,
                       double top_y, double stretch_h, double lay_speed_mps) {
  using Pose = Episode::Pose;
  const Vec3d sl(-span / 2, top_y + stretch_h, 0.15), sr(span / 2, top_y + stretch_h, 0.15);
  VRG_RETURN_IF_ERROR(e->Drive(1.0, [&](double t) {
    Pose p;
    const double u = MinJerk(t / 1.0);
    p.pinch = {left_from + (sl - left_from) * u, right_from + (sr - right_from) * u};
    p.aperture = {0.01, 0.01};
    return p;
  }));
  const Vec3d fwd(0, 0.1, 0.25), down(0, -(stretch_h - 0.03), -(stretch_h - 0.05));
  const double lay_s = Norm(down) / lay_speed_mps;
  VRG_RETURN_IF_ERROR(e->Drive(0.35 + lay_s, [&](double t) {
    Pose p;
    const Vec3d off = fwd * MinJerk(t / 0.35) + down * MinJerk((t - 0.35) / lay_s);
    p.pinch = {sl + off, sr + off};
    p.aperture = {0.01, 0.01};
    return p;
  }));
  const Vec3d end_l = sl + fwd + down, end_r = sr + fwd + down;
  return e->Drive(0.5, [&](double t) {
    Pose p;
    const Vec3d up(0, 0.2 * MinJerk((t - 0.2) / 0.3), 0);
    p.pinch = {end_l + up, end_r + up};
    p.aperture = {0.01 + 0.06 * MinJerk(t / 0.2), 0.01 + 0.06 * MinJerk(t / 0.2)};
    return p;
  });
}

Status Flatten(const SimModel& m, double lay_speed_mps, double stretch, const ClothState& s,
               Episode* e, Rng* rng, EpisodeResult* r) {
  Box3d pattern;
  for (const Vec3d& p : m.rest) pattern.Extend(p);
  const double top_y = m.options.table_top_m;
  int tidies = 0;
  // Later flings take two corners of the pattern's box, 10 % in from each side: the top edge's
  // (shoulders, waist) for Tshirts and Trousers, the hem's for Tops and Skirts, whose hem is
  // their widest straight edge (Tops held by the straps are laid down folded).
  const Category category = m.garment.category;
  const double corner_z =
      category == Category::kTop || category == Category::kSkirt ? pattern.min.z : pattern.max.z;
  // Long garments (Trousers ~1 m) are held higher, so that they hang clear of the table before
  // the fling instead of bunching on it.
  const double length = pattern.Size().z;
  const double lift_h = std::max(0.75, length + 0.1), stretch_h = std::max(0.6, length);
  const Vec3d lifted(0, top_y + lift_h, 0), left_rest(0.3, top_y + lift_h, 0);
  for (int attempt = 0; attempt < kMaxFlings; ++attempt) {
    // After the first flings, each fling is followed by a tidy (a garment left nearly flat is
    // smoothed out before it is flung again).
    if (attempt >= kFirstFlings) VRG_RETURN_IF_ERROR(Tidy(m, s, e, r, &tidies));
    // The protocol lifts and flings the garment at least once, however it landed; later attempts
    // only while it is short of flat.
    if (attempt > 0 && Coverage(m, s.positions()) >= kFlatCoverage) break;
    e->Phase("fling " + std::to_string(attempt + 1));
    const int32_t a = FirstFlingVertex(m, s, pattern, corner_z, attempt, rng);
    VRG_RETURN_IF_ERROR(PickUpFirst(s, e, a, lifted, left_rest));
    const int32_t b = SecondFlingVertex(m, s, pattern, corner_z, attempt);
    VRG_ASSIGN_OR_RETURN(const Vec3d pb, TakeSecond(s, e, b, lifted, top_y));
    const double span = stretch * Norm(m.rest[a] - m.rest[b]);
    VRG_RETURN_IF_ERROR(StretchAndFling(e, pb, lifted, span, top_y, stretch_h, lay_speed_mps));
    VRG_RETURN_IF_ERROR(e->Settle(1.0));
    r->key_frame_names.push_back("after fling " + std::to_string(attempt + 1));
    r->key_frames.push_back(s.positions());
  }
  return Tidy(m, s, e, r, &tidies);
}

}  // namespace

Rng VolunteerRng(uint64_t seed) { return Rng(seed).Fork(0x766f6c756e74ULL); }  // "volunt"

Rigid3d EpisodeStartPlacement(const SimModel& model, Task task, Rng* rng) {
  Rigid3d placement = FlatOnTable(model, 0.002);
  if (task == Task::kFlattening) {
    // Dropped from a random orientation: hanging in the air (sometimes upside down), turned by a
    // random yaw and tilted, its lowest point 5 cm above the middle of the table.
    const Quatd flip = rng->Bernoulli(0.3) ? Quatd::FromAxisAngle({1, 0, 0}, M_PI) : Quatd();
    const Quatd tilt = Quatd::FromAxisAngle({1, 0, 0}, rng->Uniform(-0.6, 0.6));
    const Quatd yaw = Quatd::FromAxisAngle({0, 1, 0}, rng->Uniform(0, 2 * M_PI));
    placement.rotation = yaw * tilt * flip * HangingUpright(model, 0).rotation;
    placement.translation = {0, 0, 0};
    Box3d b;
    for (const Vec3d& p : model.rest) b.Extend(placement * p);
    placement.translation = {-b.Center().x, model.options.table_top_m + 0.05 - b.min.y,
                             -b.Center().z};
  }
  return placement;
}

ClothSimOptions DefaultEpisodeSimOptions(Category category, Task task) {
  ClothSimOptions o = DefaultClothSimOptions(category);
  if (task != Task::kFolding) return o;
  o.self_collision_thickness_m = kFoldingLayerThicknessM;
  if (category == Category::kTshirt) o.bend_stiffness = kFoldingTshirtBendStiffness;
  return o;
}

Status VolunteerOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(hand_speed_mps > 0 && hand_speed_mps <= 3,
                                  "VolunteerOptions.hand_speed_mps", "must be in (0, 3]"));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("VolunteerOptions.place_undershoot_m", place_undershoot_m, 0, 0.2));
  VRG_RETURN_IF_ERROR(CheckOptionRange("VolunteerOptions.fold_swing", fold_swing, 0, 1.5));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("VolunteerOptions.fold_stack_grasp_inset", fold_stack_grasp_inset, 0, 0.2));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("VolunteerOptions.fold_stack_taper", fold_stack_taper, 0, 1));
  VRG_RETURN_IF_ERROR(CheckOptionRange("VolunteerOptions.fold_lift", fold_lift, 0, 1));
  VRG_RETURN_IF_ERROR(
      CheckOption(fold_grasp_spread == 0 || (fold_grasp_spread >= 0.2 && fold_grasp_spread <= 0.8),
                  "VolunteerOptions.fold_grasp_spread", "must be 0 or in [0.2, 0.8]"));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("VolunteerOptions.fold_wide_edge_share", fold_wide_edge_share, 0, 1));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("VolunteerOptions.fling_lay_speed_mps", fling_lay_speed_mps, 0.3, 3));
  VRG_RETURN_IF_ERROR(
      CheckOption(fling_stretch == 0 || (fling_stretch >= 0.5 && fling_stretch <= 1.1),
                  "VolunteerOptions.fling_stretch", "must be 0 or in [0.5, 1.1]"));
  VRG_RETURN_IF_ERROR(garment.Check());
  if (asset && asset->category != garment.category) {
    return Status::InvalidArgument(
        std::string("VolunteerOptions.asset: category ") + CategoryName(asset->category) +
        " differs from garment.category " + CategoryName(garment.category));
  }
  return sim.Check();
}

Status SetVolunteerOption(const std::string& assignment, VolunteerOptions* options) {
  std::string name, text;
  VRG_RETURN_IF_ERROR(SplitAssignment(assignment, "option", &name, &text));
  struct Field {
    const char* name;
    double VolunteerOptions::*field;
  };
  static constexpr Field kFields[] = {
      {"hand_speed_mps", &VolunteerOptions::hand_speed_mps},
      {"place_undershoot_m", &VolunteerOptions::place_undershoot_m},
      {"fold_swing", &VolunteerOptions::fold_swing},
      {"fold_stack_grasp_inset", &VolunteerOptions::fold_stack_grasp_inset},
      {"fold_stack_taper", &VolunteerOptions::fold_stack_taper},
      {"fold_lift", &VolunteerOptions::fold_lift},
      {"fold_grasp_spread", &VolunteerOptions::fold_grasp_spread},
      {"fold_wide_edge_share", &VolunteerOptions::fold_wide_edge_share},
      {"fling_lay_speed_mps", &VolunteerOptions::fling_lay_speed_mps},
      {"fling_stretch", &VolunteerOptions::fling_stretch},
  };
  double VolunteerOptions::*field = nullptr;
  for (const Field& f : kFields) {
    if (name == f.name) field = f.field;
  }
  if (!field) {
    Status st = SetClothSimOption(assignment, &options->sim);
    if (st.ok() || st.message().rfind("unknown sim option", 0) != 0) return st;
    // A misspelt volunteer option: name those too.
    std::string names;
    for (const Field& f : kFields) names += std::string(" ") + f.name;
    return Status::InvalidArgument(st.message() + "; volunteer options:" + names);
  }
  VRG_ASSIGN_OR_RETURN(const double value, ParseOptionNumber(text, "volunteer option", name));
  VolunteerOptions o = *options;
  o.*field = value;
  VRG_RETURN_IF_ERROR(o.Check());
  *options = std::move(o);
  return Status::Ok();
}

namespace {

// One fold of the rule: the pairs that must meet, the planned pick and place carried out, a
// settle, and the step's metrics (all but the exact-fold coverage, which needs the lines before).
// `folded` marks the vertices on the moving side of this or an earlier fold.
StatusOr<FoldStepResult> FoldStep(const SimModel& model, const FoldRule& rule,
                                  const VolunteerOptions& options, const ClothState& state,
                                  Episode* episode, Rng* rng, std::vector<bool>* folded) {
  FoldStepResult step;
  step.name = rule.name;
  step.line = rule.line;
  episode->Phase("fold " + rule.name);
  // The pairs that must meet: on the layer that faces up now (the top of the stack).
  const std::vector<bool> top = TopExposedVertices(state.positions());
  int64_t front = 0, back = 0;
  for (size_t i = 0; i < top.size(); ++i) {
    if (!top[i]) continue;
    front += model.garment.vertex_panel[i] == Panel::kFront;
    back += model.garment.vertex_panel[i] == Panel::kBack;
  }
  const FoldPairs pairs =
      MakeFoldPairs(model, rule.line, front >= back ? Panel::kFront : Panel::kBack, &top);
  step.pairs = static_cast<int64_t>(pairs.pairs.size());
  if (pairs.pairs.empty()) {
    return Status::InvalidArgument("fold '" + rule.name +
                                   "': no vertex pairs to measure it by (no vertex of the "
                                   "layer on top meets one across the fold line)");
  }
  const std::vector<Vec3d> before = state.positions();
  // A fold whose moving side holds layers that an earlier fold laid there carries a folded
  // stack, which is stiffer and drags the other half along when carried low (docs/EPISODES.md).
  bool stack = false;
  for (size_t i = 0; i < folded->size(); ++i)
    stack |= (*folded)[i] && SideOf(model, rule.line, i) > 0;
  GraspAlong along = rule.along;
  if (options.fold_grasp_spread > 0 || along.spread == 0) along.spread = FoldGraspSpread(options);
  const PickPlace action = PlanFold(model, state, rule.line, stack, options.fold_stack_grasp_inset,
                                    options.fold_stack_taper, along, rng);
  VRG_ASSIGN_OR_RETURN(
      step.grasped, episode->Execute(action, options.hand_speed_mps, stack ? options.fold_swing : 0,
                                     options.fold_lift));
  VRG_RETURN_IF_ERROR(episode->Settle(0.6));
  for (size_t i = 0; i < folded->size(); ++i)
    (*folded)[i] = (*folded)[i] || SideOf(model, rule.line, i) > 0;
  step.pair_distance_m = FoldPairDistance(pairs, state.positions());
  step.fit = FitFoldPairs(pairs, state.positions());
  step.stationary_drift_m = StationaryDrift(pairs, before, state.positions());
  step.coverage_after = Coverage(model, state.positions());
  return step;
}

}  // namespace

Status CheckFoldable(const GarmentAsset& g) {
  int64_t front = 0, back = 0;
  for (Panel p : g.vertex_panel) {
    front += p == Panel::kFront;
    back += p == Panel::kBack;
  }
  if (front > 0 && back > 0) return Status::Ok();
  return Status::InvalidArgument(
      "folding needs the garment's front and back panels, and this " + g.source + " " +
      CategoryName(g.category) + " has " + std::to_string(front) + " front and " +
      std::to_string(back) +
      " back vertices (an imported mesh whose layers could not be told apart; see `garment "
      "info`)");
}

StatusOr<std::unique_ptr<EpisodeStart>> StartEpisode(const VolunteerOptions& options) {
  GarmentAsset garment;
  if (options.asset) {
    garment = *options.asset;
  } else {
    VRG_ASSIGN_OR_RETURN(garment, MakeProceduralGarment(options.garment));
  }
  if (options.task == Task::kFolding) VRG_RETURN_IF_ERROR(CheckFoldable(garment));
  VRG_ASSIGN_OR_RETURN(SimModel model, CompileSimModel(std::move(garment), options.sim));
  std::unique_ptr<EpisodeStart> start(
      new EpisodeStart{std::move(model), VolunteerRng(options.garment.seed), nullptr});
  const Rigid3d placement = EpisodeStartPlacement(start->model, options.task, &start->rng);
  VRG_ASSIGN_OR_RETURN(start->state, ClothState::Create(start->model, placement));
  return start;
}

namespace {

// The whole script: settle (or the drop), then the task; `r` gets its part of the result.
Status Volunteer(const VolunteerOptions& options, const SimModel& model, const ClothState& state,
                 Rng* rng, Episode* episode, EpisodeResult* r) {
  episode->Phase(options.task == Task::kFlattening ? "drop" : "settle");
  VRG_RETURN_IF_ERROR(episode->Settle(options.task == Task::kFlattening ? 1.5 : 0.3));
  r->coverage_start = Coverage(model, state.positions());
  r->key_frame_names.push_back("start");
  r->key_frames.push_back(state.positions());
  if (options.task == Task::kFlattening) {
    VRG_RETURN_IF_ERROR(
        Flatten(model, options.fling_lay_speed_mps, FlingStretch(options), state, episode, rng, r));
    episode->Phase("done");
    return episode->End();
  }
  std::vector<bool> folded(model.rest.size(), false);  // on the moving side of an earlier fold
  std::vector<FoldLine> lines;                         // of this step and those before
  for (const FoldRule& rule : FoldRules(model, options.fold_wide_edge_share, rng)) {
    VRG_ASSIGN_OR_RETURN(FoldStepResult step,
                         FoldStep(model, rule, options, state, episode, rng, &folded));
    lines.push_back(rule.line);
    step.exact_coverage_after = Coverage(model, ExactFolds(model, lines));
    r->folds.push_back(step);
    r->key_frame_names.push_back("after " + rule.name);
    r->key_frames.push_back(state.positions());
  }
  episode->Phase("done");
  return episode->End();
}

// The script runs in a coroutine whose turns are the loop's substeps; it reads the loop's cloth
// while the loop waits for its next turn, and writes only its own part of the result.
class ScriptedVolunteer : public Pilot {
 public:
  ScriptedVolunteer(const VolunteerOptions& options, const SimModel& model, Rng rng,
                    const ClothState& state)
      : options_(options),
        model_(model),
        rng_(std::move(rng)),
        state_(state),
        script_([this](const PilotScript::Yield& yield) {
          Episode episode(model_, state_, &own_, options_.place_undershoot_m, yield);
          return Volunteer(options_, model_, state_, &rng_, &episode, &own_);
        }) {}

  StatusOr<PilotTurn> Next(const ClothState& state) override {
    if (&state != &state_) return Status::Internal("the scripted volunteer drives another cloth");
    VRG_ASSIGN_OR_RETURN(std::optional<PilotTurn> turn, script_.Next());
    if (!turn) return Status::Internal("the scripted volunteer ended without saying so");
    return std::move(*turn);
  }

  void Finish(const ClothState& state, EpisodeResult* r) override {
    r->coverage_start = own_.coverage_start;
    r->key_frame_names = own_.key_frame_names;
    r->key_frames = own_.key_frames;
    r->folds = own_.folds;
    // The simulated time as the sum of the moves' durations (substeps x substep_s per move), not
    // the clock's rounded nanoseconds: a value that differs from those in the last bits, kept so
    // that scripted recordings' footers stay bit-identical to those already made.
    r->sim_s = own_.sim_s;
  }

 private:
  const VolunteerOptions options_;
  const SimModel& model_;
  Rng rng_;
  const ClothState& state_;
  EpisodeResult own_;
  PilotScript script_;  // last: destroyed (cancelled and joined) first
};

}  // namespace

std::unique_ptr<Pilot> MakeScriptedVolunteer(const VolunteerOptions& options, const SimModel& model,
                                             Rng rng, const ClothState& state) {
  return std::make_unique<ScriptedVolunteer>(options, model, std::move(rng), state);
}

StatusOr<EpisodeResult> RunEpisode(const VolunteerOptions& options, SubstepRunner* runner) {
  SubstepRunner plain;
  if (!runner) runner = &plain;
  VRG_RETURN_IF_ERROR(options.Check());
  const int64_t wall_start_ns = MonotonicNowNs();
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<EpisodeStart> start, StartEpisode(options));
  const std::unique_ptr<Pilot> volunteer =
      MakeScriptedVolunteer(options, start->model, start->rng, *start->state);
  EpisodeResult r;
  r.task = options.task;
  r.vertices = static_cast<int64_t>(start->model.rest.size());
  return RunEpisodeLoop(start->model, start->state.get(), volunteer.get(), runner, wall_start_ns,
                        std::move(r));
}

}  // namespace vrg
