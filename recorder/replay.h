// Replay: re-simulate a recording from its input records and compare every logged frame with the
// re-simulated garment. On the build that recorded it the result is bit-identical (the simulator
// is deterministic and was fed exactly the stored float32 inputs); elsewhere the divergence says
// how far another build or platform drifts. The replay is a pilot of the episode loop
// (sim/episodes/episode_loop.h): given a runner (e.g. an EpisodeRecorder), the loop drives that
// instead of plain stepping and ends it with the replayed episode's metrics, whose start coverage
// is the recording's own. A recovered file whose footer lists gaps, or a frame taken with hands
// no input record gave, means records were lost: the replay stops at that frame and says where,
// instead of reporting the divergence that follows as a simulator bug.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/progress.h"
#include "sim/episodes/episode_loop.h"

namespace vrg {

struct ReplayReport {
  int64_t frames = 0;  // frames compared
  int64_t inputs = 0;
  int64_t substeps = 0;
  double max_divergence_m = 0;   // over all frames and vertices
  double mean_divergence_m = 0;  // mean over frames of the per-frame max
  int64_t first_divergent_frame = -1;
  bool bit_identical = true;
  bool same_build = false;  // the header's git hash is this build's
  // Records missing before frame `missing_inputs_frame` (-1: none), so the replay stopped there:
  // a recovered file's footer names the damaged bytes [missing_inputs_from, missing_inputs_to) of
  // its source; otherwise a frame was taken with hands no input record before it gave, and the
  // range is in this file (from the last input record to that frame).
  int64_t missing_inputs_frame = -1;
  uint64_t missing_inputs_from = 0, missing_inputs_to = 0;
  bool missing_inputs_in_source = false;  // the range is in the recovered file's source
  std::string recorded_git_hash;
  nlohmann::json ToJson() const;  // every field by its name
};

// `runner` may be null (plain Step). `progress` may be null.
StatusOr<ReplayReport> ReplayRecording(const std::string& path, SubstepRunner* runner,
                                       ProgressReporter* progress);

}  // namespace vrg
