// The simulator benchmark: a fixed fling-and-drop of a Tshirt (scenarios.h, "fling", 5 s at the
// default substep), run with and without self-collision, and once more as stock Bullet (Bullet's
// own link solve, batched_links=false, no self-collision): that run's Bullet step time is the
// baseline. Used by `vrgarment bench sim` and bench/sim_bench.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

struct SimBenchmarkResult {
  int64_t vertices = 0;
  int64_t substeps = 0;
  double substep_ms_p50 = 0, substep_ms_p95 = 0;  // full substep, self-collision on
  double self_collision_ms_p50 = 0;  // the proximity pass
  double ccd_ms_p50 = 0;             // continuous collisions (0 unless self_collision_ccd)
  double substep_ms_p50_no_selfcollision = 0, substep_ms_p95_no_selfcollision = 0;
  double bullet_step_ms_p50 =
      0;  // Bullet's step with the options given (our link solve by default)
  double bullet_only_ms_p50 = 0;       // baseline: stock Bullet's step
  double realtime_factor = 0;          // simulated / wall seconds, self-collision on
  std::vector<std::string> overrides;  // as given
  // Every figure, the workload, the ratio to the baseline, the VR frame (3 substeps at 90 Hz)
  // against its budget, and the goal.
  nlohmann::json ToJson() const;
};

// `overrides`: simulator options as NAME=VALUE (SetClothSimOption), applied to every run (the runs
// without self-collision still turn it off, the baseline run still uses Bullet's link solve).
StatusOr<SimBenchmarkResult> RunSimBenchmark(int target_vertices = 2000,
                                             const std::vector<std::string>& overrides = {});

}  // namespace vrg
