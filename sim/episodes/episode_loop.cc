#include "sim/episodes/episode_loop.h"

#include "core/time.h"

namespace vrg {
namespace {

// Strain above which an episode's cloth counts as torn (ClothStats::max_strain).
constexpr double kMaxStrain = 2.5;

void CheckSanity(const SimModel& m, EpisodeResult* r) {
  if (r->stats.nan_detected || r->warnings.nan_nodes > 0) r->sanity_flags.push_back("nan");
  if (r->stats.below_table_nodes > 0) r->sanity_flags.push_back("below_table");
  if (r->stats.max_strain > kMaxStrain) r->sanity_flags.push_back("strain");
  if (r->stats.deep_overlap_pairs > static_cast<int64_t>(m.rest.size()) / 100) {
    r->sanity_flags.push_back("self_overlap");
  }
  if (r->warnings.self_collision_overflow > 0) r->sanity_flags.push_back("exploded_triangles");
  // Simulated to stay free of self-intersections, the final frame's cloth still passes through
  // itself (sim/model/self_intersection.h). Without continuous collisions it nearly always does:
  // the metrics report it, the flag would say nothing.
  if (m.options.self_collision_ccd && r->stats.intersecting_edges > 0) {
    r->sanity_flags.push_back("self_intersection");
  }
  r->sanity_ok = r->sanity_flags.empty();
}

// The end-of-episode metrics, filled into `r`.
void FinishEpisode(const SimModel& model, const ClothState& state, int64_t wall_start_ns,
                   EpisodeResult* r) {
  r->coverage_final = Coverage(model, state.positions());
  r->key_frame_coverage.clear();
  for (const std::vector<Vec3d>& x : r->key_frames)
    r->key_frame_coverage.push_back(Coverage(model, x));
  r->normalized_improvement = NormalizedImprovement(r->coverage_start, r->coverage_final);
  r->alignment = AlignmentToFlat(model, state.positions());
  r->stats = ComputeClothStats(model, state);
  r->warnings = state.warnings();
  r->intersections.Add(r->stats.intersecting_edges);
  CheckSanity(model, r);
  r->wall_s = NsToSeconds(MonotonicNowNs() - wall_start_ns);
}

}  // namespace

const char* TaskName(Task task) { return task == Task::kFolding ? "folding" : "flattening"; }

std::optional<Task> ParseTask(const std::string& name) {
  if (name == "folding") return Task::kFolding;
  if (name == "flattening") return Task::kFlattening;
  return std::nullopt;
}

StatusOr<EpisodeResult> RunEpisodeLoop(const SimModel& model, ClothState* state, Pilot* pilot,
                                       SubstepRunner* runner, int64_t wall_start_ns,
                                       EpisodeResult r, const EpisodeLoopOptions& options) {
  VRG_RETURN_IF_ERROR(runner->Begin(model, *state));
  StepTimings timings;
  SelfIntersectionCounter intersections(model.garment.faces);
  const int64_t check_ns = SecondsToNs(options.intersection_check_s);
  int64_t next_check_ns = check_ns;
  for (;;) {
    VRG_ASSIGN_OR_RETURN(const PilotTurn turn, pilot->Next(*state));
    for (const std::string& phase : turn.phases) runner->Phase(phase, state->time_ns());
    if (turn.end) break;
    VRG_RETURN_IF_ERROR(runner->Substep(model, turn.hands, state));
    timings.Add(state->last_timer());
    for (const SimEvent& e : state->events()) r.events.push_back(e);
    state->ClearEvents();
    if (check_ns > 0 && state->time_ns() >= next_check_ns) {
      r.intersections.Add(intersections.Count(state->positions()).intersecting_edges);
      next_check_ns += check_ns;
    }
  }
  r.sim_s = NsToSeconds(state->time_ns());
  r.timing = timings.Summary();
  pilot->Finish(*state, &r);
  FinishEpisode(model, *state, wall_start_ns, &r);
  VRG_RETURN_IF_ERROR(runner->End(model, *state, r));
  return r;
}

}  // namespace vrg
