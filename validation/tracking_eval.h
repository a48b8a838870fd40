// The validation stage: a tracker run on an exported VR-Folding dataset and scored with
// GarmentTracking's metrics, computed as eval_tracking.py does (shared/reference/
// vrfolding-format.md §3-4; docs/VALIDATION.md):
//   D_nocs  = mean over the 4000 input points of || inv(pred_nocs) - inv(gt_nocs) || (canonical m)
//   D_chamf = (mean NN pred->GT + mean NN GT->pred) / 2 over 6000 vs 6000 task-space points
//   D_corr  = mean || pred_sim_i - gt_sim_i || over the 6000 query points
//   A_d     = fraction of evaluated frames with D_corr <= d (NaN counts as a failure)
// Input processing: 8000 garment points sampled (numpy's RandomState(video_id).permutation), one
// per 2.5 mm voxel, 4000 kept; 6000 area-weighted surface samples seeded by the video id; only
// frames inside grasp intervals; the pair (t, t+1) scores frame t+1, the last frame twice.
#pragma once

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/vec.h"

namespace vrg {

// One frame of a video, as the tracker sees it.
struct TrackFrame {
  std::vector<Vec3f> points;                // the 4000 input points (task space, m)
  std::vector<Vec3f> gt_nocs;               // their GT NOCS
  std::vector<Vec3f> gt_surface;            // the 6000 surface samples at this frame (task space)
  std::vector<std::array<uint8_t, 3>> rgb;  // the input points' colours
};

// What a tracker returns for frame t+1.
struct TrackPrediction {
  std::vector<Vec3f> nocs;     // per input point
  std::vector<Vec3f> surface;  // task-space position of each query NOCS point
};

class Tracker {
 public:
  virtual ~Tracker() = default;
  // First frame of a video: its frame, and the query NOCS points (GT surface NOCS, or perturbed).
  // The instance's canonical mesh (NOCS vertices, triangles), known to category-level trackers;
  // called before Init.
  virtual void SetCanonicalMesh(const std::vector<Vec3f>& nocs_vertices,
                                const std::vector<int32_t>& faces) {}
  virtual void Init(const TrackFrame& first, const std::vector<Vec3f>& first_nocs,
                    const std::vector<Vec3f>& query_nocs) = 0;
  // Frame t+1 (GT fields empty except for the oracle).
  virtual TrackPrediction Track(const TrackFrame& next) = 0;
};

// "oracle": GT as prediction (all distances 0 in GT-init mode): checks the data itself.
// "knn": NOCS propagated frame to frame (each new point takes the predicted NOCS of its nearest
// point in the previous frame), and each query NOCS point placed at the mean position of the 4
// new points whose NOCS are nearest (a CPU baseline, not GarmentTracking's network).
// "mesh": the canonical mesh deformed to the points (validation/mesh_tracker.h): NOCS-based
// correspondences on the first frame, then per frame a damped constant-velocity prediction and up
// to 6 rounds of closest-point correspondences, each solved with an as-rigid-as-possible
// regulariser so occluded parts follow; NOCS travel through the mesh. Level with "knn" on folding,
// worse on a fling (docs/VALIDATION.md).
std::unique_ptr<Tracker> MakeTracker(const std::string& name);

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

// The scores of one category on one task (the paper's Table 1 has a row per task and category).
struct TaskMetrics {
  int64_t frames = 0, videos = 0;
  double d_nocs = 0, d_chamf_m = 0, d_corr_m = 0;
  std::array<double, 5> accuracy{};
};

struct CategoryMetrics {
  // Per task ("folding", "flattening"; "unknown" for videos without an episode id), when known.
  std::map<std::string, TaskMetrics> by_task;
  int64_t frames = 0, videos = 0;
  double d_nocs = 0, d_chamf_m = 0, d_corr_m = 0;  // means over frames (NaN skipped)
  std::array<double, 5> accuracy{};                // A_3, A_5, A_8, A_10, A_15 cm
  double fps = 0;                                  // tracker frames/s
  // Data integrity, on every 20th input point of every evaluated frame: distance to the GT mesh
  // (mm), NOCS error against the mesh's NOCS at the closest point, grasped ids out of range.
  double point_mesh_mm_mean = 0, point_mesh_mm_max = 0, nocs_error_mean = 0;
  int64_t bad_grip_ids = 0;
  std::vector<std::vector<double>> d_corr_per_video;  // for the plot
};

struct ValidationReport {
  std::string task;  // from the dataset's episodes ("folding", "flattening", "mixed")
  std::map<std::string, CategoryMetrics> categories;
};

constexpr std::array<double, 5> kAccuracyThresholdsM = {0.03, 0.05, 0.08, 0.10, 0.15};

StatusOr<ValidationReport> Validate(const std::string& dataset, const ValidateOptions& options);
nlohmann::json ValidationReportJson(const ValidationReport& r, const ValidateOptions& o);
std::string ValidationReportMarkdown(const ValidationReport& r, const ValidateOptions& o);
// D_corr over time: one panel per category, one line per video (PNG).
Status WriteDCorrPlot(const std::string& path, const ValidationReport& r);

// Scores a prediction zarr in GarmentTracking's layout (ours or theirs) against the dataset's
// category (for the NOCS box): every samples/<key> with point_cloud/{pred_nocs, gt_nocs} and
// mesh_points/{pred_sim_points, gt_sim_points}.
StatusOr<CategoryMetrics> ScorePredictions(const std::string& prediction_zarr,
                                           const std::string& dataset, const std::string& category);

// ---- the metric functions (tested against known answers)
double NocsDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt,
                    double max_edge_m);
double ChamferDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b);
double CorrespondenceDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt);
std::array<double, 5> Accuracies(const std::vector<double>& d_corr);
// find_valid_grip_intervals: per frame the interval id, or -1 outside grasp intervals.
std::vector<int> GripIntervals(const std::vector<bool>& grasping);

}  // namespace vrg
