#include "bench/sim_benchmark.h"

#include "sim/cloth/scenarios.h"

namespace vrg {

StatusOr<SimBenchmarkResult> RunSimBenchmark(int target_vertices,
                                             const std::vector<std::string>& overrides) {
  ScenarioOptions o;
  o.intersection_check_s = 0;  // the benchmark times the simulator alone
  o.scenario = Scenario::kFling;
  o.garment.category = Category::kTshirt;
  o.garment.target_vertices = target_vertices;
  o.sim = DefaultClothSimOptions(Category::kTshirt);
  for (const std::string& kv : overrides) VRG_RETURN_IF_ERROR(SetClothSimOption(kv, &o.sim));
  VRG_RETURN_IF_ERROR(o.sim.Check());
  o.seconds = 5;
  VRG_ASSIGN_OR_RETURN(const ScenarioResult with, RunScenario(o));
  o.sim.self_collision = false;  // neither pass (continuous collisions included)
  o.sim.self_collision_ccd = false;
  VRG_ASSIGN_OR_RETURN(const ScenarioResult without, RunScenario(o));
  o.sim.batched_links = false;
  o.sim.own_table_contacts = false;
  o.sim.exact_table_contacts = false;
  VRG_ASSIGN_OR_RETURN(const ScenarioResult stock, RunScenario(o));
  SimBenchmarkResult r;
  r.overrides = overrides;
  r.vertices = with.vertices;
  r.substeps = with.substeps;
  r.substep_ms_p50 = with.timing.total_ms_p50;
  r.substep_ms_p95 = with.timing.total_ms_p95;
  r.self_collision_ms_p50 = with.timing.self_collision_ms_p50;
  r.ccd_ms_p50 = with.timing.ccd_ms_p50;
  r.substep_ms_p50_no_selfcollision = without.timing.total_ms_p50;
  r.substep_ms_p95_no_selfcollision = without.timing.total_ms_p95;
  r.bullet_step_ms_p50 = without.timing.bullet_ms_p50;
  r.bullet_only_ms_p50 = stock.timing.bullet_ms_p50;
  r.realtime_factor = with.realtime_factor;
  return r;
}

nlohmann::json SimBenchmarkResult::ToJson() const {
  const double frame_budget_ms = 1000.0 / 90;
  return {{"workload", "fling-and-drop, Tshirt seed 0, 5 s at 1/240 s"},
          {"vertices", vertices},
          {"substeps", substeps},
          {"substep_ms_p50", substep_ms_p50},
          {"substep_ms_p95", substep_ms_p95},
          {"self_collision_ms_p50", self_collision_ms_p50},
          {"ccd_ms_p50", ccd_ms_p50},
          {"substep_ms_p50_no_selfcollision", substep_ms_p50_no_selfcollision},
          {"substep_ms_p95_no_selfcollision", substep_ms_p95_no_selfcollision},
          {"bullet_step_ms_p50", bullet_step_ms_p50},
          {"bullet_only_ms_p50", bullet_only_ms_p50},
          {"ratio_to_bullet_only", substep_ms_p50 / bullet_only_ms_p50},
          {"realtime_factor", realtime_factor},
          {"vr_frame_ms_p50_3_substeps", 3 * substep_ms_p50},
          {"vr_frame_budget_ms", frame_budget_ms},
          {"goal_substep_ms_p50", 1.0},
          {"overrides", overrides}};
}

}  // namespace vrg
