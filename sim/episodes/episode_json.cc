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
                      {"intersecting_edges", r.stats.intersecting_edges},
                      {"self_intersection", r.intersections.ToJson()},
                      {"below_table_nodes", r.stats.below_table_nodes},
                      {"nan_detected", r.stats.nan_detected},
                      {"grasp_events", grasps},
                      {"sim_s", r.sim_s}};
  if (r.max_lag_s >= 0) j["max_lag_ms"] = 1e3 * r.max_lag_s;
  return j;
}

nlohmann::json ScenarioResultJson(const ScenarioOptions& o, const ScenarioResult& r) {
  int64_t grasps = 0;
  for (const SimEvent& e : r.events) grasps += e.type == SimEventType::kGrasp;
  return {{"scenario", ScenarioName(o.scenario)},
          {"category", CategoryName(o.garment.category)},
          {"seed", o.garment.seed},
          {"vertices", r.vertices},
          {"seconds", o.seconds},
          {"substeps", r.substeps},
          {"substep_s", o.sim.substep_s},
          {"self_collision", o.sim.self_collision},
          {"settled_speed_mps", r.settled_speed_mps},
          {"settled_speed_max_mps", r.settled_speed_max_mps},
          {"coverage", r.coverage},
          {"max_speed_mps", r.stats.max_speed_mps},
          {"mean_speed_mps", r.stats.mean_speed_mps},
          {"below_table_nodes", r.stats.below_table_nodes},
          {"min_height_above_table_m", r.stats.min_height_above_table_m},
          {"max_height_above_table_m", r.stats.max_height_above_table_m},
          {"self_overlap_pairs", r.stats.self_overlap_pairs},
          {"intersecting_edges", r.stats.intersecting_edges},
          {"self_intersection", r.intersections.ToJson()},
          {"intersecting_edges_per_frame", r.intersecting_edges_per_frame},
          {"max_strain", r.stats.max_strain},
          {"mean_strain", r.stats.mean_strain},
          {"nan_detected", r.stats.nan_detected},
          {"grasp_events", grasps},
          {"events", SimEventsJson(r.events)},
          {"lifted_height_m", r.lifted_height_m},
          {"grasped_ids", r.grasped_ids},
          {"warnings",
           {{"nan_nodes", r.warnings.nan_nodes},
            {"speed_clamps", r.warnings.speed_clamps},
            {"overstretch_substeps", r.warnings.overstretch_substeps},
            {"self_collision_overflow", r.warnings.self_collision_overflow},
            {"unresolved_collisions", r.warnings.unresolved_collisions}}},
          {"substep_ms_p50", r.timing.total_ms_p50},
          {"substep_ms_p95", r.timing.total_ms_p95},
          {"bullet_ms_p50", r.timing.bullet_ms_p50},
          {"self_collision_ms_p50", r.timing.self_collision_ms_p50},
          {"ccd_ms_p50", r.timing.ccd_ms_p50},
          {"wall_s", r.wall_s},
          {"realtime_factor", r.realtime_factor}};
}

nlohmann::json EpisodeRunJson(const VolunteerOptions& options, const EpisodeResult& r) {
  nlohmann::json j = EpisodeMetricsJson(r);
  j["category"] = CategoryName(options.garment.category);
  j["seed"] = options.garment.seed;
  j["events"] = SimEventsJson(r.events);
  j["wall_s"] = r.wall_s;
  j["substep_ms_p50"] = r.timing.total_ms_p50;
  j["substep_ms_p95"] = r.timing.total_ms_p95;
  j["bullet_ms_p50"] = r.timing.bullet_ms_p50;
  j["self_collision_ms_p50"] = r.timing.self_collision_ms_p50;
  j["ccd_ms_p50"] = r.timing.ccd_ms_p50;
  j["unresolved_collisions"] = r.warnings.unresolved_collisions;
  return j;
}

}  // namespace vrg
