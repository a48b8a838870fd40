#include "sim/episodes/episode_json.h"

#include <cmath>

#include "core/time.h"

namespace vrg {

nlohmann::json SimEventJson(const SimEvent& e) {
  return {{"time_s", NsToSeconds(e.time_ns)},
          {"type", e.type == SimEventType::kGrasp ? "grasp" : "release"},
          {"hand", HandSideName(e.hand)},
          {"vertex", e.vertex},
          {"nodes", e.count}};
}

nlohmann::json SimEventsJson(const std::vector<SimEvent>& events) {
  nlohmann::json a = nlohmann::json::array();
  for (const SimEvent& e : events) a.push_back(SimEventJson(e));
  return a;
}

nlohmann::json EpisodeMetricsJson(const EpisodeResult& r) {
  nlohmann::json folds = nlohmann::json::array(), pair_cm = nlohmann::json::array(),
                 coverage_after = nlohmann::json::array(),
                 exact_coverage_after = nlohmann::json::array();
  for (const FoldStepResult& f : r.folds) {
    folds.push_back(
        {{"name", f.name},
         {"line",
          {{"point", {f.line.point.x, f.line.point.y}},
           {"direction", {f.line.direction.x, f.line.direction.y}}}},
         {"pairs", f.pairs},
         {"grasped", f.grasped},
         {"pair_distance_cm", 100 * f.pair_distance_m},
         {"placement_offset_cm", {100 * f.fit.translation.x, 100 * f.fit.translation.y}},
         {"placement_rotation_deg", f.fit.angle_rad * 180 / M_PI},
         {"rigid_residual_cm", 100 * f.fit.residual_m},
         {"stationary_drift_cm", 100 * f.stationary_drift_m},
         {"coverage_after", f.coverage_after},
         {"exact_coverage_after", f.exact_coverage_after}});
    pair_cm.push_back(100 * f.pair_distance_m);
    coverage_after.push_back(f.coverage_after);
    exact_coverage_after.push_back(f.exact_coverage_after);
  }
  nlohmann::json key_frames = nlohmann::json::array();
  for (size_t k = 0; k < r.key_frame_names.size() && k < r.key_frame_coverage.size(); ++k)
    key_frames.push_back({{"name", r.key_frame_names[k]}, {"coverage", r.key_frame_coverage[k]}});
  int64_t grasps = 0;
  for (const SimEvent& e : r.events) grasps += e.type == SimEventType::kGrasp;
  nlohmann::json j = {{"task", TaskName(r.task)},
                      {"vertices", r.vertices},
                      {"coverage_start", r.coverage_start},
                      {"coverage_final", r.coverage_final},
                      {"normalized_improvement", r.normalized_improvement},
                      {"alignment_distance_m", r.alignment.mean_distance_m},
                      {"fold_pair_distance_cm", pair_cm},
                      {"coverage_after_folds", coverage_after},
                      {"coverage_after_exact_folds", exact_coverage_after},
                      {"folds", folds},
                      {"key_frames", key_frames},
                      {"sanity_ok", r.sanity_ok},
                      {"sanity_flags", r.sanity_flags},
                      {"max_strain", r.stats.max_strain},
                      {"self_overlap_pairs", r.stats.self_overlap_pairs},
                      {"below_table_nodes", r.stats.below_table_nodes},
                      {"nan_detected", r.stats.nan_detected},
                      {"grasp_events", grasps},
                      {"sim_s", r.sim_s}};
  if (r.max_lag_s >= 0) j["max_lag_ms"] = 1e3 * r.max_lag_s;
  return j;
}

}  // namespace vrg
