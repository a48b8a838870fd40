// The validation stage: a tracker run on an exported VR-Folding dataset and scored with
// GarmentTracking's metrics (validation/metrics.h) as eval_tracking.py computes them (docs/
// VALIDATION.md). Input processing as GarmentTracking's loader (validation/samples.h); only frames
// inside grasp intervals; the pair (t, t+1) scores frame t+1, the last frame twice.
#pragma once

#include <map>
#include <string>

#include "core/progress.h"
#include "core/status.h"
#include "validation/metrics.h"
#include "validation/tracker.h"

namespace vrg {

enum class InitMode { kGt, kNoise1, kNoise2, kNoise3 };

struct ValidateOptions {
  std::string split = "test";  // "train", "val", "test" or "all"
  std::string splits_json;     // a splits.json; empty = GarmentTracking's split (8,1,1, seed 0)
  std::string tracker = "knn";
  InitMode init = InitMode::kGt;
  // Also write the predictions in GarmentTracking's layout: DIR/<Category>/prediction.zarr and
  // DIR/<Category>/config.yaml (for their eval_tracking.py). Empty = none.
  std::string predictions_out;
  // Score an external model instead of a built-in tracker: the command runs once with
  // VRG_DATASET, VRG_SPLIT and VRG_PREDICTION_DIR set and must write
  // $VRG_PREDICTION_DIR/<Category>/prediction.zarr for every category it predicts.
  std::string model_cmd;
  Status Check() const;
};

struct ValidationReport {
  std::string task;  // from the dataset's episodes ("folding", "flattening", "mixed")
  std::map<std::string, CategoryMetrics> categories;
};

// `progress` (may be null) counts the videos tracked.
StatusOr<ValidationReport> Validate(const std::string& dataset, const ValidateOptions& options,
                                    ProgressReporter* progress = nullptr);

}  // namespace vrg
