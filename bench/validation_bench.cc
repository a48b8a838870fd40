// The tracker benchmark: a folding episode of a 2,000-vertex Top recorded by the scripted
// volunteer, rendered at 10 fps (4 views), exported, then validated with each built-in tracker.
// Reports the trackers' frames/s (time inside Track() only) and, as the in-run baseline, the oracle
// run's whole validation time per frame (data loading, input sampling, metrics: everything but
// the tracking). The goal: >= 15 frames/s on 2 CPU cores.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/time.h"
#include "dataset/vrfolding_export.h"
#include "recorder/episode_recorder.h"
#include "render/render_store.h"
#include "validation/tracking_eval.h"

namespace vrg {
namespace {

int Main() {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir =
      std::string(tmp ? tmp : "/tmp") + "/vrg_validation_bench_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  VolunteerOptions vo;
  vo.task = Task::kFolding;
  vo.garment.category = Category::kTop;
  vo.garment.seed = 1;
  vo.sim = DefaultEpisodeSimOptions(Category::kTop, vo.task);
  EpisodeRecorderOptions ro;
  ro.path = dir + "/folding_Top_000001.vrgrec";
  ro.episode_id = "folding_Top_000001";
  ro.task = "folding";
  ro.seed = 1;
  ro.wall_clock_unix_ns = 0;
  {
    EpisodeRecorder rec(ro, nullptr);
    StatusOr<EpisodeResult> r = RunEpisode(vo, &rec);
    if (!r.ok()) return std::fprintf(stderr, "%s\n", r.status().message().c_str()), 1;
  }
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/renders.zarr");
  RenderJobOptions rj;
  StatusOr<RenderReport> rr =
      RenderRecording(ro.path, *LoadRig("vrfolding"), *LoadLights("default"), rj, *store, nullptr);
  if (!rr.ok()) return std::fprintf(stderr, "%s\n", rr.status().message().c_str()), 1;
  StatusOr<ExportReport> er =
      ExportVrFolding({dir + "/renders.zarr"}, dir + "/ds.zarr", ExportOptions(), nullptr);
  if (!er.ok()) return std::fprintf(stderr, "%s\n", er.status().message().c_str()), 1;
  std::printf(
      "validation_bench: folding Top, 2000 vertices, %lld exported frames at 10 fps, 2 cores\n",
      static_cast<long long>(er->frames));
  double oracle_ms = 0;
  for (const char* tracker : {"oracle", "knn", "mesh"}) {
    ValidateOptions o;
    o.split = "all";
    o.tracker = tracker;
    const int64_t t0 = MonotonicNowNs();
    StatusOr<ValidationReport> v = Validate(dir + "/ds.zarr", o);
    const double wall = NsToSeconds(MonotonicNowNs() - t0);
    if (!v.ok()) return std::fprintf(stderr, "%s\n", v.status().message().c_str()), 1;
    const CategoryMetrics& c = v->categories.at("Top");
    const double per_frame_ms = 1000 * wall / std::max<int64_t>(1, c.frames);
    if (std::string(tracker) == "oracle") oracle_ms = per_frame_ms;
    std::printf(
        "  %-6s tracker %7.1f frames/s, validation %6.1f ms/frame (%.2fx the oracle's), D_corr "
        "%.2f cm over %lld frames\n",
        tracker, c.fps, per_frame_ms, per_frame_ms / oracle_ms, 100 * c.d_corr_m,
        static_cast<long long>(c.frames));
  }
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace vrg

int main() { return vrg::Main(); }
