// The one episode loop. Every episode, scripted, live or replayed, is a pilot that says what the
// hands do before each substep, a runner that steps the cloth (and records it), and this loop
// between them. The loop owns the cloth: a pilot reads it and never writes it, so a new pilot (a
// mouse, a new glove) is one class, and every pilot is recorded, paced and scored alike.
//   scripted: the volunteer (sim/episodes/volunteer.h) plans from the cloth it sees;
//   live:     the hands a device source reports (recorder/live_episode.h);
//   replayed: a recording's input records (recorder/replay.h).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/episodes/episode_metrics.h"
#include "sim/model/self_intersection.h"

namespace vrg {

enum class Task { kFlattening, kFolding };
const char* TaskName(Task task);
std::optional<Task> ParseTask(const std::string& name);

struct FoldStepResult {
  std::string name;            // e.g. "left sleeve", "left-right", "up-down"
  FoldLine line;               // in the pattern plane
  int64_t pairs = 0;           // vertex pairs that must meet
  bool grasped = false;        // both hands held the cloth while carrying
  double pair_distance_m = 0;  // after the step
  // The best horizontal rigid motion of the folded layer onto its partners after the step: how
  // much of pair_distance_m is placement (offset, rotation) and what remains (residual).
  FoldPairFit fit;
  double stationary_drift_m = 0;
  double coverage_after = 0;
  // Coverage after this step had every step so far been exact (ExactFolds): the reference.
  double exact_coverage_after = 0;
};

struct EpisodeResult {
  Task task = Task::kFolding;
  std::vector<FoldStepResult> folds;
  double coverage_start = 0, coverage_final = 0, normalized_improvement = 0;
  AlignmentResult alignment;  // to the flat T-pose, at the end
  ClothStats stats;           // at the end
  SimWarnings warnings;
  // The exact self-intersection statistic, sampled through the episode (EpisodeLoopOptions) and
  // at its end (final_edges, as stats.intersecting_edges).
  SelfIntersectionTrack intersections;
  std::vector<SimEvent> events;
  bool sanity_ok = true;
  std::vector<std::string> sanity_flags;  // e.g. "nan", "below_table", "strain", "not_settled"
  double sim_s = 0, wall_s = 0;
  // What the substeps cost (wall time, so not deterministic: kept out of recordings).
  SubstepTiming timing;
  // Live episodes: the most the simulator fell behind the clock (a hitch); -1 otherwise.
  double max_lag_s = -1;
  int64_t vertices = 0;
  // Positions at key moments (start, after each action), for previews.
  std::vector<std::string> key_frame_names;
  std::vector<std::vector<Vec3d>> key_frames;
  std::vector<double> key_frame_coverage;  // coverage of each key frame
};

// What steps the cloth. By default each substep is a plain Step(); the recorder's session
// substitutes its own runner, which logs the inputs and frames around the Step (recorder/).
class SubstepRunner {
 public:
  virtual ~SubstepRunner() = default;
  // Once the model and the initial state exist, before the first substep.
  virtual Status Begin(const SimModel& model, const ClothState& state) { return Status::Ok(); }
  // Must advance `state` by exactly one Step(model, hands, state). Events stay in the state for
  // the caller to drain. A failed Status aborts the episode with it.
  virtual Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                         ClothState* state) {
    return Step(model, hands, state);
  }
  // The task phase changes, e.g. "settle", "fling 1", "fold left-right", "done".
  virtual void Phase(const std::string& name, int64_t time_ns) {}
  // After the last substep, with the episode's metrics (before the loop returns them).
  virtual Status End(const SimModel& model, const ClothState& state, const EpisodeResult& result) {
    return Status::Ok();
  }
};

// What a pilot says before a substep.
struct PilotTurn {
  // Task phases that begin here, before the substep (e.g. "drop", "fling 1", "done").
  std::vector<std::string> phases;
  // The episode ends here, after `phases`; `hands` are then ignored.
  bool end = false;
  std::array<HandInput, 2> hands{};
};

// What drives the hands of an episode.
class Pilot {
 public:
  virtual ~Pilot() = default;
  // The turn before the next substep, given the cloth as it stands (the one the loop steps).
  virtual StatusOr<PilotTurn> Next(const ClothState& state) = 0;
  // After the last substep, before the metrics: the pilot's own part of the result (the start
  // coverage and key frames, fold steps, lag).
  virtual void Finish(const ClothState& state, EpisodeResult* r) {}
};

struct EpisodeLoopOptions {
  // How often the loop counts the cloth's intersecting edges (simulated s; ~4 ms a count for a
  // 2,000-vertex garment): every recorded frame at 25 Hz by default; 0 only at the end (live
  // episodes, where a count would stall the VR loop; their recordings are counted afterwards).
  double intersection_check_s = 0.04;
};

// Runs an episode from `state` until the pilot ends it: runner->Begin; per substep the pilot's
// turn, its phases to the runner, runner->Substep, the events and step timing into the result;
// then r.sim_s (the simulated time), pilot->Finish, the end-of-episode metrics (coverage,
// improvement, alignment, statistics, sanity flags, wall time since `wall_start_ns`) and
// runner->End. `r` comes in with what the caller knows (task, vertex count).
StatusOr<EpisodeResult> RunEpisodeLoop(const SimModel& model, ClothState* state, Pilot* pilot,
                                       SubstepRunner* runner, int64_t wall_start_ns,
                                       EpisodeResult r, const EpisodeLoopOptions& options = {});

}  // namespace vrg
