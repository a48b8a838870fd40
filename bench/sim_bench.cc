// The simulator benchmark (bench/sim_benchmark.h) as a stand-alone program: medians over
// repetitions of the per-run p50/p95 substep costs. `vrgarment bench sim` runs one repetition.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench/sim_benchmark.h"

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  std::vector<vrg::SimBenchmarkResult> runs;
  for (int i = 0; i < repetitions; ++i) {
    auto r = vrg::RunSimBenchmark();
    if (!r.ok()) {
      std::fprintf(stderr, "sim_bench: %s\n", r.status().message().c_str());
      return 1;
    }
    runs.push_back(*r);
  }
  auto median = [&](double vrg::SimBenchmarkResult::*field) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  using R = vrg::SimBenchmarkResult;
  const double base = median(&R::bullet_only_ms_p50);
  std::printf(
      "sim_bench: fling-and-drop, Tshirt, %lld vertices, %lld substeps, %d repetitions "
      "(medians)\n",
      static_cast<long long>(runs[0].vertices), static_cast<long long>(runs[0].substeps),
      repetitions);
  std::printf("%-44s %8s %8s\n", "", "ms", "ratio");
  std::printf("%-44s %8.3f %8.2f\n", "bullet_only_ms_p50 (stock Bullet, baseline)", base, 1.0);
  std::printf("%-44s %8.3f %8.2f\n", "bullet_step_ms_p50 (with the batched links)",
              median(&R::bullet_step_ms_p50), median(&R::bullet_step_ms_p50) / base);
  std::printf("%-44s %8.3f %8.2f\n", "substep_ms_p50_no_selfcollision",
              median(&R::substep_ms_p50_no_selfcollision),
              median(&R::substep_ms_p50_no_selfcollision) / base);
  std::printf("%-44s %8.3f %8.2f\n", "substep_ms_p50 (with self-collision)",
              median(&R::substep_ms_p50), median(&R::substep_ms_p50) / base);
  std::printf("%-44s %8.3f %8.2f\n", "substep_ms_p95 (with self-collision)",
              median(&R::substep_ms_p95), median(&R::substep_ms_p95) / base);
  std::printf("%-44s %8.3f %8.2f\n", "self_collision_ms_p50", median(&R::self_collision_ms_p50),
              median(&R::self_collision_ms_p50) / base);
  std::printf("%-44s %8.2f\n", "realtime_factor", median(&R::realtime_factor));
  return 0;
}
