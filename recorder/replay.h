// Replay: re-simulate a recording from its input records and compare every logged frame with the
// re-simulated garment. On the build that recorded it the result is bit-identical (the simulator
// is deterministic and was fed exactly the stored float32 inputs); elsewhere the divergence says
// how far another build or platform drifts. The replay is a pilot of the episode loop
// (sim/episodes/episode_loop.h): given a runner (e.g. an EpisodeRecorder), the loop drives that
// instead of plain stepping and ends it with the replayed episode's metrics, whose start coverage
// is the recording's own.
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
  std::string recorded_git_hash;
  nlohmann::json ToJson() const;  // every field by its name
};

// `runner` may be null (plain Step). `progress` may be null.
StatusOr<ReplayReport> ReplayRecording(const std::string& path, SubstepRunner* runner,
                                       ProgressReporter* progress);

}  // namespace vrg
