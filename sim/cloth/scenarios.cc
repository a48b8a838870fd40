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

// A right-hand script: pinch point and aperture as functions of time. `anchor` is the pinch
// point's target on the cloth, fixed when the hand arrives.
struct PinchScript {
  double arrive_start = 0.3, arrive_end = 0.8;  // descend onto the point
  double close_end = 0.95;                      // pinch closes
  double release = 1e9;                         // pinch opens at this time
};

constexpr double kOpenAperture = 0.07;
constexpr double kClosedAperture = 0.01;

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
  VRG_RETURN_IF_ERROR(garment.Check());
  return sim.Check();
}

StatusOr<ScenarioResult> RunScenario(const ScenarioOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  VRG_ASSIGN_OR_RETURN(GarmentAsset garment, MakeProceduralGarment(options.garment));
  VRG_ASSIGN_OR_RETURN(const SimModel model, CompileSimModel(std::move(garment), options.sim));
  const ClothSimOptions& o = model.options;

  Rigid3d placement;
  switch (options.scenario) {
    case Scenario::kDrop: {
      // Flat, 15 cm up, tilted 10 degrees about z so that it does not land perfectly flat.
      placement = FlatOnTable(model, 0.15);
      placement.rotation = Quatd::FromAxisAngle({0, 0, 1}, 10 * M_PI / 180) * placement.rotation;
      break;
    }
    case Scenario::kPile:
      placement = HangingUpright(model, o.table_top_m + 0.05);
      break;
    case Scenario::kLift:
    case Scenario::kFling:
      placement = FlatOnTable(model, 0.002);
      break;
  }
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ClothState> state, ClothState::Create(model, placement));

  // Right-hand script for lift and fling.
  const bool scripted = options.scenario == Scenario::kLift || options.scenario == Scenario::kFling;
  const int32_t target_vertex = options.scenario == Scenario::kLift
                                    ? PickFrontVertex(model, 0.25, 0.25)
                                    : PickFrontVertex(model, -0.45, 0.7);
  PinchScript script;
  if (options.scenario == Scenario::kLift) script.release = 2.25;
  if (options.scenario == Scenario::kFling) script.release = 3.3;
  Vec3d anchor;  // where the pinch meets the cloth, fixed at arrive_start
  bool anchored = false;
  const Vec3d pinch_in_wrist = PinchPointInWrist();

  ScenarioResult result;
  result.vertices = static_cast<int64_t>(model.rest.size());
  const int64_t n_substeps = static_cast<int64_t>(std::llround(options.seconds / o.substep_s));
  StepTimings timings;
  timings.Reserve(n_substeps);
  const int64_t wall_start_ns = MonotonicNowNs();
  std::array<HandInput, 2> hands{};
  const int64_t window = std::max<int64_t>(1, std::llround(0.1 / o.substep_s));
  std::vector<Vec3d> window_start;
  for (int64_t k = 0; k < n_substeps; ++k) {
    if (k == n_substeps - window) window_start = state->positions();
    const double t = static_cast<double>(k + 1) * o.substep_s;
    hands[1] = HandInput();
    if (scripted && t >= script.arrive_start) {
      if (!anchored) {
        anchor = state->positions()[target_vertex] + Vec3d(0, 0.006, 0);
        anchored = true;
      }
      const Vec3d above = anchor + Vec3d(0, 0.12, 0);
      Vec3d pinch = Lerp(above, anchor, MinJerk(t, script.arrive_start, script.arrive_end));
      double aperture = kOpenAperture;
      aperture +=
          (kClosedAperture - kOpenAperture) * MinJerk(t, script.arrive_end, script.close_end);
      if (t >= script.release) {
        aperture = kOpenAperture;
      }
      if (options.scenario == Scenario::kLift) {
        pinch += Vec3d(0, 0.40, 0) * MinJerk(t, script.close_end, 1.75);
        pinch += Vec3d(0, 0.30, 0) * MinJerk(t, 2.3, 2.8);  // move away after letting go
      } else {
        pinch += Vec3d(0, 0.50, 0) * MinJerk(t, script.close_end, 1.6);
        // Two flings along z (peak hand speed ~1.6 m/s), then lay it down and let go.
        if (t > 1.6 && t < 2.6) pinch += Vec3d(0, 0, 0.2 * std::sin(2 * M_PI * (t - 1.6) / 0.5));
        pinch += Vec3d(0, -0.45, -0.2) * MinJerk(t, 2.6, 3.2);
        pinch += Vec3d(0, 0.30, 0) * MinJerk(t, 3.4, 3.8);
      }
      Rigid3d world_from_wrist;
      world_from_wrist.translation = pinch - pinch_in_wrist;
      hands[1] = MakeScriptedHand(HandSide::kRight, world_from_wrist, aperture, SecondsToNs(t));
    }
    VRG_RETURN_IF_ERROR(Step(model, hands, state.get()));
    timings.Add(state->last_timer());
    for (const SimEvent& e : state->events()) result.events.push_back(e);
    state->ClearEvents();
    if (state->grasp(HandSide::kRight).count) {
      double top = -INFINITY;
      for (const Vec3d& p : state->positions()) top = std::max(top, p.y);
      if (top - o.table_top_m > result.lifted_height_m) {
        result.lifted_height_m = top - o.table_top_m;
        result.grasped_ids = state->GripVertexIds(HandSide::kRight);
      }
    }
  }
  result.wall_s = NsToSeconds(MonotonicNowNs() - wall_start_ns);
  result.substeps = state->substeps();
  result.realtime_factor = result.wall_s > 0 ? options.seconds / result.wall_s : 0;
  result.timing = timings.Summary();
  result.stats = ComputeClothStats(model, *state);
  result.coverage = Coverage(model, state->positions());
  if (!window_start.empty()) {
    std::vector<double> speeds;
    speeds.reserve(window_start.size());
    const double span_s = static_cast<double>(window) * o.substep_s;
    for (size_t i = 0; i < window_start.size(); ++i) {
      speeds.push_back(Norm(state->positions()[i] - window_start[i]) / span_s);
    }
    result.settled_speed_max_mps = *std::max_element(speeds.begin(), speeds.end());
    result.settled_speed_mps = Percentile(speeds, 0.95);
  }
  result.warnings = state->warnings();
  result.final_positions = state->positions();
  return result;
}

}  // namespace vrg
