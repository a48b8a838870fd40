// The render benchmark (bench/render_benchmark.h) as a stand-alone program: medians over
// repetitions of full-pipeline and trace-only frames/s. `vrgarment bench render` runs one.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench/render_benchmark.h"

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const int frames = argc > 2 ? std::max(1, std::atoi(argv[2])) : 40;
  std::vector<vrg::RenderBenchmarkResult> runs;
  for (int i = 0; i < repetitions; ++i) {
    auto r = vrg::RunRenderBenchmark(frames, 0);
    if (!r.ok()) {
      std::fprintf(stderr, "render_bench: %s\n", r.status().message().c_str());
      return 1;
    }
    runs.push_back(*r);
  }
  auto median = [&](double vrg::RenderBenchmarkResult::*field) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  using R = vrg::RenderBenchmarkResult;
  std::printf("render_bench: %d x %dx%d views, %d frames, %d threads, %d repetitions (medians)\n",
              runs[0].views, runs[0].width, runs[0].height, frames, runs[0].threads, repetitions);
  std::printf("%-40s %8.1f\n", "ceiling_fps (trace only, baseline)", median(&R::ceiling_fps));
  std::printf("%-40s %8.1f\n", "fps (full pipeline)", median(&R::fps));
  std::printf("%-40s %8.2f\n", "ratio", median(&R::ratio));
  std::printf("%-40s %8.1f\n", "render_ms per frame", median(&R::render_ms));
  std::printf("%-40s %8.1f\n", "fusion_ms per frame", median(&R::fusion_ms));
  std::printf("%-40s %8.1f\n", "write_ms per frame", median(&R::write_ms));
  return 0;
}
