// Predictions in GarmentTracking's layout (prediction.zarr, read by its eval_tracking.py): written
// by the validation stage for its own trackers, run by an external model, and scored.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "validation/metrics.h"
#include "validation/samples.h"
#include "validation/tracker.h"
#include "zarr/zarr_store.h"

namespace vrg {

// One evaluated frame pair (t, t+1): the group named after frame t holds frame t+1.
struct PredictionFrame {
  std::string key;                                     // frame t's sample key
  std::string video;                                   // the video id
  int64_t video_frame = 0;                             // t in the video
  int interval = 0;                                    // its grasp interval
  int interval_frame = 0;                              // t's index in that interval
  const std::vector<Vec3f>* prev_nocs = nullptr;       // the NOCS predicted for frame t
  const std::vector<Vec3f>* query_nocs = nullptr;      // the query NOCS points
  const std::vector<Vec3f>* gt_nocs_points = nullptr;  // their GT NOCS
  const TrackFrame* input = nullptr;                   // frame t+1 with its GT
  const TrackPrediction* prediction = nullptr;
  const Sample* gt = nullptr;  // frame t+1's sample (GT mesh)
};

// DIR/<Category>/prediction.zarr (replaced) and DIR/<Category>/config.yaml pointing at the
// dataset's category.
class PredictionWriter {
 public:
  static StatusOr<std::unique_ptr<PredictionWriter>> Create(const std::string& dir,
                                                            const std::string& dataset,
                                                            const std::string& category,
                                                            const std::string& split,
                                                            const std::string& tracker);
  Status Write(const PredictionFrame& f);

 private:
  explicit PredictionWriter(ZarrStore store) : store_(std::move(store)) {}
  ZarrStore store_;
  std::string category_;
  int64_t batch_idx_ = 0;
};

// Runs an external model's command once (VRG_DATASET, VRG_SPLIT and VRG_PREDICTION_DIR exported)
// and scores every DIR/<Category>/prediction.zarr it wrote; without `predictions_dir` into a
// temporary folder, removed however scoring ends.
StatusOr<std::map<std::string, CategoryMetrics>> RunAndScoreModel(
    const std::string& dataset, const std::string& split, const std::string& model_cmd,
    const std::string& predictions_dir, const std::vector<std::string>& categories);

// Scores a prediction zarr in GarmentTracking's layout (ours or theirs) against the dataset's
// category (for the NOCS box): every samples/<key> with point_cloud/{pred_nocs, gt_nocs} and
// mesh_points/{pred_sim_points, gt_sim_points}.
StatusOr<CategoryMetrics> ScorePredictions(const std::string& prediction_zarr,
                                           const std::string& dataset, const std::string& category);

}  // namespace vrg
