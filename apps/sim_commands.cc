// `vrgarment simulate` and `vrgarment bench sim`.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "bench/sim_benchmark.h"
#include "core/time.h"
#include "sim/cloth/scenarios.h"
#include "sim/episodes/episode_json.h"
#include "sim/episodes/preview.h"
#include "sim/episodes/volunteer.h"

namespace vrg {
namespace {

struct SimulateArgs {
  std::string task;  // empty: run --scenario
  std::string preview;
  std::string category = "Tshirt";
  uint64_t seed = 0;
  std::string scenario = "drop";
  double seconds = NAN;  // NaN: the scenario's default
  int vertices = GarmentOptions().target_vertices;
  bool no_self_collision = false;
  int iterations = ClothSimOptions().position_iterations;
  bool json = false;
  std::vector<std::string> set;  // NAME=VALUE overrides of ClothSimOptions
};

double DefaultSeconds(Scenario s) {
  switch (s) {
    case Scenario::kDrop:
      return 3;
    case Scenario::kPile:
      return 3;
    case Scenario::kLift:
      return 3.5;
    case Scenario::kFling:
      return 5;
  }
  return 3;
}

// The garment and simulator options shared by scenarios and tasks (a task's episode defaults,
// DefaultEpisodeSimOptions, where `task` is given).
void SetGarmentAndSim(const SimulateArgs& a, const Task* task, GarmentOptions* garment,
                      ClothSimOptions* sim) {
  garment->category = *ParseCategory(a.category);
  garment->seed = a.seed;
  garment->target_vertices = a.vertices;
  *sim = task ? DefaultEpisodeSimOptions(garment->category, *task)
              : DefaultClothSimOptions(garment->category);
  sim->self_collision = !a.no_self_collision;
  sim->position_iterations = a.iterations;
}

void PrintIntersections(const SelfIntersectionTrack& t) {
  std::printf("  intersecting     %lld edges at the end; %lld of %lld counts had any (most %lld)\n",
              static_cast<long long>(t.final_edges), static_cast<long long>(t.frames_with_any),
              static_cast<long long>(t.frames), static_cast<long long>(t.max_edges));
}

int RunTask(const SimulateArgs& a) {
  VolunteerOptions o;
  o.task = *ParseTask(a.task);
  SetGarmentAndSim(a, &o.task, &o.garment, &o.sim);
  for (const std::string& assignment : a.set) {
    if (const Status st = SetVolunteerOption(assignment, &o); !st.ok()) {
      return ReportError(st.message());
    }
  }
  StatusOr<EpisodeResult> r = RunEpisode(o);
  if (!r.ok()) return ReportError(r.status().message());
  if (!a.preview.empty()) {
    StatusOr<GarmentAsset> g = MakeProceduralGarment(o.garment);
    StatusOr<SimModel> m = g.ok() ? CompileSimModel(*g, o.sim) : StatusOr<SimModel>(g.status());
    const std::string title = std::string(TaskName(o.task)) + " " + a.category + " seed " +
                              std::to_string(a.seed) + " (simulated)";
    const Status st =
        m.ok() ? WriteTopDownSheet(a.preview, *m, r->key_frames, r->key_frame_names, title)
               : m.status();
    if (!st.ok()) return ReportError(st.message());
  }
  const nlohmann::json j = EpisodeRunJson(o, *r);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s %s seed %llu: %lld vertices, %.1f s simulated in %.1f s wall (%.2fx real time)\n",
              TaskName(o.task), a.category.c_str(), static_cast<unsigned long long>(a.seed),
              static_cast<long long>(r->vertices), r->sim_s, r->wall_s,
              r->wall_s > 0 ? r->sim_s / r->wall_s : 0);
  std::printf(
      "  substep          p50 %.2f ms (Bullet %.2f, self-collision %.2f, continuous %.2f), p95 "
      "%.2f ms\n",
      r->timing.total_ms_p50, r->timing.bullet_ms_p50, r->timing.self_collision_ms_p50,
      r->timing.ccd_ms_p50, r->timing.total_ms_p95);
  std::printf("  coverage         %.3f -> %.3f\n", r->coverage_start, r->coverage_final);
  for (const FoldStepResult& f : r->folds) {
    std::printf(
        "  fold %-12s  pairs %4lld  %s  pair distance %.1f cm  drift %.1f cm  coverage %.3f "
        "(exact fold %.3f)\n",
        f.name.c_str(), static_cast<long long>(f.pairs), f.grasped ? "held" : "SLIPPED",
        100 * f.pair_distance_m, 100 * f.stationary_drift_m, f.coverage_after,
        f.exact_coverage_after);
  }
  std::string flags;
  for (const std::string& f : r->sanity_flags) flags += " " + f;
  std::printf("  sanity           %s%s (max strain %.2f)\n",
              r->sanity_ok ? "ok" : "FAILED:", flags.c_str(), r->stats.max_strain);
  PrintIntersections(r->intersections);
  if (!a.preview.empty()) std::printf("  preview          %s\n", a.preview.c_str());
  return 0;
}

int RunSimulate(const SimulateArgs& a) {
  if (!a.task.empty()) return RunTask(a);
  ScenarioOptions o;
  o.scenario = *ParseScenario(a.scenario);
  SetGarmentAndSim(a, nullptr, &o.garment, &o.sim);
  for (const std::string& assignment : a.set) {
    if (const Status st = SetClothSimOption(assignment, &o.sim); !st.ok()) {
      return ReportError(st.message());
    }
  }
  o.seconds = std::isnan(a.seconds) ? DefaultSeconds(o.scenario) : a.seconds;
  StatusOr<ScenarioResult> r = RunScenario(o);
  if (!r.ok()) return ReportError(r.status().message());
  const nlohmann::json j = ScenarioResultJson(o, *r);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf(
      "%s %s seed %llu: %lld vertices, %.2f s simulated in %lld substeps (%.2f s wall, %.2fx "
      "real time)\n",
      a.scenario.c_str(), a.category.c_str(), static_cast<unsigned long long>(a.seed),
      static_cast<long long>(r->vertices), o.seconds, static_cast<long long>(r->substeps),
      r->wall_s, r->realtime_factor);
  std::printf("  settled speed    p95 %.4f m/s, max %.4f m/s (displacement over the last 0.1 s)\n",
              r->settled_speed_mps, r->settled_speed_max_mps);
  std::printf("  coverage         %.3f of the flat garment's top-down area\n", r->coverage);
  std::printf("  height           %.4f .. %.4f m above the table, %lld nodes below it\n",
              r->stats.min_height_above_table_m, r->stats.max_height_above_table_m,
              static_cast<long long>(r->stats.below_table_nodes));
  std::printf("  strain           max %.3f, mean %.4f\n", r->stats.max_strain,
              r->stats.mean_strain);
  std::printf("  self-overlaps    %lld vertex pairs closer than %.1f mm\n",
              static_cast<long long>(r->stats.self_overlap_pairs),
              o.sim.self_collision_thickness_m * 1000);
  PrintIntersections(r->intersections);
  for (const SimEvent& e : r->events) {
    std::printf("  %-15s  t=%.3f s, %s hand, vertex %d (%d nodes)\n",
                e.type == SimEventType::kGrasp ? "grasp" : "release", NsToSeconds(e.time_ns),
                HandSideName(e.hand), e.vertex, e.count);
  }
  if (r->lifted_height_m > 0) std::printf("  lifted           %.3f m\n", r->lifted_height_m);
  std::printf(
      "  substep          p50 %.3f ms, p95 %.3f ms (Bullet %.3f ms, self-collision %.3f ms, "
      "continuous %.3f ms)\n",
      r->timing.total_ms_p50, r->timing.total_ms_p95, r->timing.bullet_ms_p50,
      r->timing.self_collision_ms_p50, r->timing.ccd_ms_p50);
  std::printf("  warnings         nan %lld, speed clamps %lld, overstretch %lld\n",
              static_cast<long long>(r->warnings.nan_nodes),
              static_cast<long long>(r->warnings.speed_clamps),
              static_cast<long long>(r->warnings.overstretch_substeps));
  return 0;
}

int RunBenchSim(bool json, int vertices, const std::vector<std::string>& overrides) {
  StatusOr<SimBenchmarkResult> r = RunSimBenchmark(vertices, overrides);
  if (!r.ok()) return ReportError(r.status().message());
  const nlohmann::json j = r->ToJson();
  if (json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("sim benchmark: %s, %lld vertices, %lld substeps\n",
              j["workload"].get<std::string>().c_str(), static_cast<long long>(r->vertices),
              static_cast<long long>(r->substeps));
  std::printf(
      "  substep with self-collision     p50 %.3f ms  p95 %.3f ms (self-collision %.3f ms, "
      "continuous %.3f ms)\n",
      r->substep_ms_p50, r->substep_ms_p95, r->self_collision_ms_p50, r->ccd_ms_p50);
  std::printf("  substep without self-collision  p50 %.3f ms  p95 %.3f ms\n",
              r->substep_ms_p50_no_selfcollision, r->substep_ms_p95_no_selfcollision);
  std::printf("  Bullet's step in it              p50 %.3f ms\n", r->bullet_step_ms_p50);
  std::printf("  stock Bullet alone (baseline)   p50 %.3f ms; full substep = %.2fx baseline\n",
              r->bullet_only_ms_p50, r->substep_ms_p50 / r->bullet_only_ms_p50);
  std::printf(
      "  real-time factor %.2fx; 3 substeps per 90 Hz frame = %.2f ms of %.2f ms "
      "(goal: substep p50 <= 1.0 ms)\n",
      r->realtime_factor, 3 * r->substep_ms_p50, j["vr_frame_budget_ms"].get<double>());
  return 0;
}

}  // namespace

void AddSimCommands(CLI::App* app, int* exit_code) {
  {
    auto a = std::make_shared<SimulateArgs>();
    CLI::App* sim = app->add_subcommand(
        "simulate", "Run a canned cloth scenario (drop, pile, lift, fling) and print statistics");
    sim->add_option("--category,-c", a->category, "Garment category")
        ->capture_default_str()
        ->check(CLI::IsMember({"Tshirt", "Trousers", "Top", "Skirt"}));
    sim->add_option("--seed,-s", a->seed, "Garment seed")->capture_default_str();
    sim->add_option("--scenario", a->scenario,
                    "drop: fall onto the table; pile: collapse into a heap; lift: pinch a point "
                    "and lift it; fling: lift, fling and lay down")
        ->capture_default_str()
        ->check(CLI::IsMember({"drop", "pile", "lift", "fling"}));
    sim->add_option("--seconds", a->seconds, "Simulated time (default: 3, lift 3.5, fling 5)");
    sim->add_option("--task", a->task,
                    "Run a scripted-volunteer episode instead of a scenario: flattening or "
                    "folding")
        ->check(CLI::IsMember({"folding", "flattening"}));
    sim->add_option("--preview", a->preview,
                    "With --task: write a PNG contact sheet of top-down views (start, after each "
                    "action)");
    sim->add_option("--vertices,-n", a->vertices, "Garment vertex budget")
        ->capture_default_str()
        ->check(CLI::Range(300, 20000));
    sim->add_option("--iterations", a->iterations, "Bullet position iterations per substep")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    sim->add_flag("--no-self-collision", a->no_self_collision, "Disable our self-collision pass");
    sim->add_option("--set", a->set,
                    "Override an option, NAME=VALUE (repeatable): any simulator option (names "
                    "as in docs/SIMULATION.md and recording headers, e.g. --set friction=0.8) "
                    "and, with --task, hand_speed_mps, place_undershoot_m, fold_swing, "
                    "fold_stack_grasp_inset, fold_stack_taper, fold_lift, fold_grasp_spread, "
                    "fold_wide_edge_share, fling_lay_speed_mps and fling_stretch");
    sim->add_flag("--json", a->json,
                  "Machine-readable output: settled_speed_mps, below_table_nodes, "
                  "self_overlap_pairs, intersecting_edges, max_strain, grasp_events, nan_detected, "
                  "timings, ...");
    sim->callback([a, exit_code] { *exit_code = RunSimulate(*a); });
  }
  {
    CLI::App* bench = app->add_subcommand("bench", "Built-in benchmarks");
    bench->require_subcommand(1);
    auto json = std::make_shared<bool>(false);
    auto vertices = std::make_shared<int>(2000);
    auto overrides = std::make_shared<std::vector<std::string>>();
    CLI::App* sim = bench->add_subcommand(
        "sim", "Substep cost of a fixed fling-and-drop, with stock Bullet alone as the baseline");
    sim->add_option("--vertices,-n", *vertices, "Garment vertex budget")->capture_default_str();
    sim->add_flag("--json", *json,
                  "Machine-readable output: substep_ms_p50, substep_ms_p95, "
                  "substep_ms_p50_no_selfcollision, bullet_step_ms_p50, bullet_only_ms_p50 "
                  "(stock Bullet), realtime_factor, vertices");
    sim->add_option("--set", *overrides,
                    "Override a simulator option for every run, NAME=VALUE (repeatable), e.g. "
                    "--set position_iterations=5");
    sim->callback([json, vertices, overrides, exit_code] {
      *exit_code = RunBenchSim(*json, *vertices, *overrides);
    });
  }
}

}  // namespace vrg
