// GarmentTracking's metrics, computed as its eval_tracking.py does (docs/VALIDATION.md):
//   D_nocs  = mean over the 4000 input points of || inv(pred_nocs) - inv(gt_nocs) || (canonical m)
//   D_chamf = (mean NN pred->GT + mean NN GT->pred) / 2 over 6000 vs 6000 task-space points
//   D_corr  = mean || pred_sim_i - gt_sim_i || over the 6000 query points
//   A_d     = fraction of evaluated frames with D_corr <= d (NaN counts as a failure)
// and the per-category and per-task scores they add up to.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/vec.h"

namespace vrg {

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
  std::vector<std::string> video_names;               // the same order
};

constexpr std::array<double, 5> kAccuracyThresholdsM = {0.03, 0.05, 0.08, 0.10, 0.15};

// The metric functions (tested against known answers).
double NocsDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt,
                    double max_edge_m);
double ChamferDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b);
double CorrespondenceDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt);
std::array<double, 5> Accuracies(const std::vector<double>& d_corr);
// find_valid_grip_intervals: per frame the interval id, or -1 outside grasp intervals.
std::vector<int> GripIntervals(const std::vector<bool>& grasping);

// The mean of the finite values (NaN when there are none).
double MeanOfFinite(const std::vector<double>& v);

}  // namespace vrg
