#include "sim/cloth/scenarios.h"

#include <algorithm>
#include <cmath>

#include "core/options.h"
#include "core/stats.h"
#include "core/time.h"
#include "sim/cloth/coverage.h"
#include "sim/cloth/hand_model.h"

namespace vrg {
namespace {

// Minimum-jerk blend 0 -> 1 over [t0, t1].
double MinJerk(double t, double t0, double t1) {
  if (t <= t0) return 0;
  if (t >= t1) return 1;
  const double u = (t - t0) / (t1 - t0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

Vec3d Lerp(const Vec3d& a, const Vec3d& b, double s) { return a + (b - a) * s; }

// The front (top, when flat) vertex nearest to a point of the pattern given as fractions of the
// garment's half extents from its centre.
int32_t PickFrontVertex(const SimModel& m, double fx, double fz) {
  Box3d b;
  for (const Vec3d& p : m.rest) b.Extend(p);
  const Vec3d c = b.Center(), h = b.Size() * 0.5;
  const Vec3d goal(c.x + fx * h.x, 0, c.z + fz * h.z);
  int32_t best = 0;
  double best_d = INFINITY;
  for (size_t i = 0; i < m.rest.size(); ++i) {
    if (m.garment.vertex_panel[i] == Panel::kBack) continue;
    const double d = std::hypot(m.rest[i].x - goal.x, m.rest[i].z - goal.z);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int32_t>(i);
    }
  }
  return best;
}

constexpr double kOpenAperture = 0.07;
constexpr double kClosedAperture = 0.01;

// Where the garment starts.
Rigid3d ScenarioPlacement(const SimModel& model, Scenario scenario) {
  switch (scenario) {
    case Scenario::kDrop: {
      // Flat, 15 cm up, tilted 10 degrees about z so that it does not land perfectly flat.
      Rigid3d placement = FlatOnTable(model, 0.15);
      placement.rotation = Quatd::FromAxisAngle({0, 0, 1}, 10 * M_PI / 180) * placement.rotation;
      return placement;
    }
    case Scenario::kPile:
      return HangingUpright(model, model.options.table_top_m + 0.05);
    case Scenario::kLift:
    case Scenario::kFling:
      break;
  }
  return FlatOnTable(model, 0.002);
}

// The right hand of lift and fling: it descends onto a front vertex (arrive_start..arrive_end),
// pinches (..close_end), lifts it and, for fling, flings it twice along z, lays it down, and lets
// go at `release`. The pinch point's target on the cloth is fixed when the hand starts to descend.
class RightHandScript {
 public:
  RightHandScript(const SimModel& model, Scenario scenario)
      : scenario_(scenario),
        active_(scenario == Scenario::kLift || scenario == Scenario::kFling),
        target_vertex_(scenario == Scenario::kLift ? PickFrontVertex(model, 0.25, 0.25)
                                                   : PickFrontVertex(model, -0.45, 0.7)),
        release_(scenario == Scenario::kLift ? 2.25 : 3.3) {}

  // The hand at simulated time `t` (s), given the cloth before that substep.
  HandInput At(double t, const ClothState& state) {
    if (!active_ || t < kArriveStart) return HandInput();
    if (!anchored_) {
      anchor_ = state.positions()[target_vertex_] + Vec3d(0, 0.006, 0);
      anchored_ = true;
    }
    const Vec3d above = anchor_ + Vec3d(0, 0.12, 0);
    Vec3d pinch = Lerp(above, anchor_, MinJerk(t, kArriveStart, kArriveEnd));
    double aperture = kOpenAperture;
    aperture += (kClosedAperture - kOpenAperture) * MinJerk(t, kArriveEnd, kCloseEnd);
    if (t >= release_) aperture = kOpenAperture;
    if (scenario_ == Scenario::kLift) {
      pinch += Vec3d(0, 0.40, 0) * MinJerk(t, kCloseEnd, 1.75);
      pinch += Vec3d(0, 0.30, 0) * MinJerk(t, 2.3, 2.8);  // move away after letting go
    } else {
      pinch += Vec3d(0, 0.50, 0) * MinJerk(t, kCloseEnd, 1.6);
      // Two flings along z (peak hand speed ~1.6 m/s), then lay it down and let go.
      if (t > 1.6 && t < 2.6) pinch += Vec3d(0, 0, 0.2 * std::sin(2 * M_PI * (t - 1.6) / 0.5));
      pinch += Vec3d(0, -0.45, -0.2) * MinJerk(t, 2.6, 3.2);
      pinch += Vec3d(0, 0.30, 0) * MinJerk(t, 3.4, 3.8);
    }
    Rigid3d world_from_wrist;
    world_from_wrist.translation = pinch - PinchPointInWrist();
    return MakeScriptedHand(HandSide::kRight, world_from_wrist, aperture, SecondsToNs(t));
  }

 private:
  static constexpr double kArriveStart = 0.3, kArriveEnd = 0.8;  // descend onto the point
  static constexpr double kCloseEnd = 0.95;                      // the pinch has closed
  const Scenario scenario_;
  const bool active_;
  const int32_t target_vertex_;
  const double release_;  // the pinch opens (s)
  Vec3d anchor_;
  bool anchored_ = false;
};

// Node speeds from displacement since `window_start`, `span_s` ago: the 95th percentile and the
// maximum into `r`.
void SetSettledSpeeds(const std::vector<Vec3d>& window_start, const std::vector<Vec3d>& now,
                      double span_s, ScenarioResult* r) {
  if (window_start.empty()) return;
  std::vector<double> speeds;
  speeds.reserve(window_start.size());
  for (size_t i = 0; i < window_start.size(); ++i) {
    speeds.push_back(Norm(now[i] - window_start[i]) / span_s);
  }
  r->settled_speed_max_mps = *std::max_element(speeds.begin(), speeds.end());
  r->settled_speed_mps = Percentile(speeds, 0.95);
}

// While the right hand holds cloth: the garment's highest point, and what is held there.
void TrackLift(const SimModel& model, const ClothState& state, ScenarioResult* r) {
  if (!state.grasp(HandSide::kRight).count) return;
  double top = -INFINITY;
  for (const Vec3d& p : state.positions()) top = std::max(top, p.y);
  if (top - model.options.table_top_m > r->lifted_height_m) {
    r->lifted_height_m = top - model.options.table_top_m;
    r->grasped_ids = state.GripVertexIds(HandSide::kRight);
  }
}

}  // namespace

const char* ScenarioName(Scenario s) {
  switch (s) {
    case Scenario::kDrop:
      return "drop";
    case Scenario::kPile:
      return "pile";
    case Scenario::kLift:
      return "lift";
    case Scenario::kFling:
      return "fling";
  }
  return "?";
}

std::optional<Scenario> ParseScenario(const std::string& name) {
  for (Scenario s : {Scenario::kDrop, Scenario::kPile, Scenario::kLift, Scenario::kFling}) {
    if (name == ScenarioName(s)) return s;
  }
  return std::nullopt;
}

Status ScenarioOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(seconds > 0 && seconds <= 600, "ScenarioOptions.seconds",
                                  "must be in (0, 600], got " + FormatNumber(seconds)));
  VRG_RETURN_IF_ERROR(CheckOption(intersection_check_s >= 0 && std::isfinite(intersection_check_s),
                                  "ScenarioOptions.intersection_check_s", "must be >= 0"));
  VRG_RETURN_IF_ERROR(garment.Check());
  return sim.Check();
}

StatusOr<ScenarioResult> RunScenario(const ScenarioOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  VRG_ASSIGN_OR_RETURN(GarmentAsset garment, MakeProceduralGarment(options.garment));
  VRG_ASSIGN_OR_RETURN(const SimModel model, CompileSimModel(std::move(garment), options.sim));
  const double dt = model.options.substep_s;
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ClothState> state,
                       ClothState::Create(model, ScenarioPlacement(model, options.scenario)));
  RightHandScript right_hand(model, options.scenario);

  ScenarioResult result;
  result.vertices = static_cast<int64_t>(model.rest.size());
  const int64_t n_substeps = static_cast<int64_t>(std::llround(options.seconds / dt));
  StepTimings timings;
  timings.Reserve(n_substeps);
  const int64_t wall_start_ns = MonotonicNowNs();
  std::array<HandInput, 2> hands{};
  const int64_t window = std::max<int64_t>(1, std::llround(0.1 / dt));
  std::vector<Vec3d> window_start;
  SelfIntersectionCounter intersections(model.garment.faces);
  const int64_t check_every =
      options.intersection_check_s > 0
          ? std::max<int64_t>(1, std::llround(options.intersection_check_s / dt))
          : 0;
  for (int64_t k = 0; k < n_substeps; ++k) {
    if (k == n_substeps - window) window_start = state->positions();
    hands[1] = right_hand.At(static_cast<double>(k + 1) * dt, *state);
    VRG_RETURN_IF_ERROR(Step(model, hands, state.get()));
    timings.Add(state->last_timer());
    for (const SimEvent& e : state->events()) result.events.push_back(e);
    state->ClearEvents();
    TrackLift(model, *state, &result);
    if (check_every > 0 && (k + 1) % check_every == 0) {
      const int64_t n = intersections.Count(state->positions()).intersecting_edges;
      result.intersecting_edges_per_frame.push_back(n);
      result.intersections.Add(n);
    }
  }
  result.wall_s = NsToSeconds(MonotonicNowNs() - wall_start_ns);
  result.substeps = state->substeps();
  result.realtime_factor = result.wall_s > 0 ? options.seconds / result.wall_s : 0;
  result.timing = timings.Summary();
  result.stats = ComputeClothStats(model, *state);
  result.intersections.Add(result.stats.intersecting_edges);
  result.coverage = Coverage(model, state->positions());
  SetSettledSpeeds(window_start, state->positions(), static_cast<double>(window) * dt, &result);
  result.warnings = state->warnings();
  result.final_positions = state->positions();
  return result;
}

}  // namespace vrg
