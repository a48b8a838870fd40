// `vrgarment render` and `vrgarment bench render`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "bench/render_benchmark.h"
#include "core/time.h"
#include "recording/recording_reader.h"
#include "render/gl/osmesa/osmesa_context.h"
#include "render/image_compare.h"
#include "render/render_store.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

struct RenderArgs {
  std::vector<std::string> recordings;
  std::string rig = "vrfolding";
  std::string lights = "default";
  std::string config;
  std::string out;
  double fps = 10;
  int points = 30000;
  int threads = 0;
  bool cloud_table = false, no_cloud_hands = false, no_shadows = false;
  std::string preview;
  int64_t preview_frame = -1;
  std::string format = "zarr";
  std::string compression = "lz4:1";
  std::string depth_noise = "none";
  std::string backend = "embree";
  uint64_t depth_noise_seed = 0;
  bool json = false;
  bool print_config = false;
};

// A recording that was not closed cleanly renders the intact frames the scan found; say so.
void WarnIncomplete(const RecordingReader& r) {
  std::fprintf(
      stderr,
      "vrgarment: warning: %s was not closed cleanly (cut off%s): rendering the %lld "
      "intact frames found by scanning it; `vrgarment recording recover` writes a "
      "clean copy\n",
      r.path().c_str(),
      r.damaged_bytes() > 0
          ? (" or damaged, " + std::to_string(r.damaged_bytes()) + " bytes skipped").c_str()
          : "",
      static_cast<long long>(r.frames()));
}

// "NAME[:LEVEL]" of --compression.
StatusOr<BloscCodec> ParseCodec(const std::string& text) {
  BloscCodec c;
  const size_t colon = text.find(':');
  c.cname = text.substr(0, colon);
  if (colon != std::string::npos) {
    char* end = nullptr;
    c.clevel = static_cast<int>(std::strtol(text.c_str() + colon + 1, &end, 10));
    if (!end || *end) c.clevel = -1;
  }
  if (const Status st = c.Check(); !st.ok())
    return Status::InvalidArgument("--compression '" + text + "': " + st.message());
  return c;
}

StatusOr<RenderJobOptions> JobOptions(const RenderArgs& a, const RigConfig& rig) {
  RenderJobOptions o;
  o.format = a.format == "files" ? RenderFormat::kFiles : RenderFormat::kZarr;
  o.fps = a.fps;
  o.fusion.max_points = a.points;
  o.fusion.include_table = a.cloud_table;
  o.fusion.include_hands = !a.no_cloud_hands;
  o.fusion.seed = rig.seed;
  o.renderer.threads = a.threads;
  o.renderer.shadows = !a.no_shadows;
  o.preview_png = a.preview;
  o.preview_frame = a.preview_frame;
  o.depth_noise.model = *ParseDepthNoise(a.depth_noise);
  o.depth_noise.seed = a.depth_noise_seed;
  o.backend = a.backend;
  if (a.backend == "gl") o.renderer_factory = MakeGlViewRenderer;
  VRG_ASSIGN_OR_RETURN(o.codec, ParseCodec(a.compression));
  VRG_RETURN_IF_ERROR(CheckRenderMemory(rig, o));
  return o;
}

void PrintRenderSummary(const RenderArgs& a, const std::string& file, const RenderReport& r) {
  if (a.json) {
    nlohmann::json j = r.ToJson();
    j["recording"] = file;
    j["group"] = a.out + "/" + r.group;
    std::cout << j.dump() << std::endl;
    return;
  }
  std::printf(
      "%s -> %s/%s: %lld frames (%lld rendered, %lld already there) in %.1f s; per frame "
      "%.1f ms render, %.1f ms fusion, %.1f ms write, %.2f MB on disk%s\n",
      file.c_str(), a.out.c_str(), r.group.c_str(), static_cast<long long>(r.frames),
      static_cast<long long>(r.frames_rendered), static_cast<long long>(r.frames_skipped), r.wall_s,
      r.render_ms_per_frame, r.fusion_ms_per_frame, r.write_ms_per_frame,
      1e-6 * r.bytes_per_frame(),
      r.recording_complete ? "" : " (from a recording that was not closed cleanly)");
}

// One recording into the store, with its progress line and summary; false when it failed.
bool RenderOne(const RenderArgs& a, const std::string& file, const RigConfig& rig,
               const LightsConfig& lights, const RenderJobOptions& o, const ZarrStore& store) {
  int64_t total = 0;  // an estimate for the progress line until the frames are selected
  {
    StatusOr<std::unique_ptr<RecordingReader>> r = RecordingReader::Open(file);
    if (!r.ok()) {
      ReportError(r.status().message());
      return false;
    }
    total = static_cast<int64_t>(std::ceil((*r)->frames() * a.fps / (*r)->header().frame_rate_hz));
    if (!(*r)->complete()) WarnIncomplete(**r);
  }
  ProgressReporter progress(
      "render " + file, total, "frames",
      {a.json ? ProgressReporter::Mode::kQuiet : ProgressReporter::Mode::kAuto});
  StatusOr<RenderReport> r = RenderRecording(file, rig, lights, o, store, &progress);
  progress.Finish();
  if (!r.ok()) {
    ReportError(r.status().message());
    return false;
  }
  PrintRenderSummary(a, file, *r);
  return true;
}

int RunRender(const RenderArgs& a) {
  StatusOr<RigConfig> rig = LoadRig(a.config.empty() ? a.rig : a.config);
  if (!rig.ok()) return ReportError(rig.status().message());
  StatusOr<LightsConfig> lights = LoadLights(a.config.empty() ? a.lights : a.config);
  if (!lights.ok()) return ReportError(lights.status().message());
  if (a.print_config) {
    std::cout << RenderConfigJson(*rig, *lights).dump(2) << "\n";
    return 0;
  }
  if (a.recordings.empty() || a.out.empty()) {
    ReportError("render: give recordings and --out (or --print-config); see --help");
    return 2;  // a usage error
  }
  StatusOr<RenderJobOptions> o = JobOptions(a, *rig);
  if (!o.ok()) return ReportError(o.status().message());
  // A store this run creates and renders nothing into (every recording refused) is removed again.
  const bool existed = std::filesystem::exists(a.out);
  StatusOr<ZarrStore> store = ZarrStore::Open(a.out, /*zarr_root=*/a.format == "zarr");
  if (!store.ok()) return ReportError(store.status().message());
  int failed = 0;
  for (size_t i = 0; i < a.recordings.size(); ++i) {
    if (i == 1) o->preview_png.clear();  // the preview is of the first recording
    failed += !RenderOne(a, a.recordings[i], *rig, *lights, *o, *store);
  }
  if (!a.preview.empty() && failed == 0 && !a.json) std::printf("preview: %s\n", a.preview.c_str());
  if (!existed && failed == static_cast<int>(a.recordings.size())) {
    std::error_code ec;
    std::filesystem::remove_all(a.out, ec);
  }
  return failed > 0 ? 1 : 0;
}

int RunRenderCompare(const std::string& a, const std::string& b, bool json) {
  StatusOr<StoreComparison> c = CompareRenderStores(a, b);
  if (!c.ok()) return ReportError(c.status().message());
  nlohmann::json all = c->all.ToJson();
  if (json) {
    all["views"] = c->views;
    all["groups"] = c->groups;
    std::cout << all.dump(2) << "\n";
    return 0;
  }
  auto line = [](const std::string& name, const nlohmann::json& g) {
    std::printf("  %-32s masks %.4f %%, depth within 1 mm %.4f %%, NOCS %.2e, RGB PSNR %.1f dB\n",
                name.c_str(), 100 * g["mask_agreement"].get<double>(),
                100 * g["depth_within_1mm"].get<double>(), g["nocs_mean_difference"].get<double>(),
                g["rgb_psnr_db"].get<double>());
  };
  std::printf(
      "%s vs %s: %lld views of %zu recordings (depth and NOCS on garment pixels both see, "
      "one-pixel erosion)\n",
      a.c_str(), b.c_str(), static_cast<long long>(c->views), c->groups.size());
  for (auto it = c->groups.begin(); it != c->groups.end(); ++it) line(it.key(), it.value());
  line("all", all);
  return 0;
}

int RunBenchRender(bool json, int frames, int threads, const std::string& backend) {
  StatusOr<RenderBenchmarkResult> r =
      backend == "gl" ? RunRenderBenchmark(frames, threads, "gl", MakeGlViewRenderer)
                      : RunRenderBenchmark(frames, threads);
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    std::cout << r->ToJson().dump(2) << "\n";
    return 0;
  }
  std::printf("render benchmark: %d x %dx%d views, %d frames, %d threads\n", r->views, r->width,
              r->height, r->frames, r->threads);
  std::printf(
      "  full pipeline   %6.1f frames/s (render %.1f ms, fusion %.1f ms, write %.1f ms per "
      "frame)\n",
      r->fps, r->render_ms, r->fusion_ms, r->write_ms);
  std::printf("  trace ceiling   %6.1f frames/s (refit + primary rays only)\n", r->ceiling_fps);
  std::printf("  ratio           %6.2f\n", r->ratio);
  if (!r->backend.empty()) {
    std::printf("  %-15s %6.1f frames/s (render %.1f ms per frame), %.2f of Embree's pipeline\n",
                (r->backend + " pipeline").c_str(), r->backend_fps, r->backend_render_ms,
                r->backend_ratio);
  }
  return 0;
}

}  // namespace

void AddRenderCommands(CLI::App* app, int* exit_code) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* r = app->add_subcommand(
      "render",
      "Re-render recordings with a camera rig and lights (Embree): per view RGB, z-depth, "
      "instance mask and NOCS, a fused labelled point cloud, into a zarr v2 render store");
  r->add_option("recordings", a->recordings, "Recordings (.vrgrec)")->check(CLI::ExistingFile);
  CLI::Option* rig_option =
      r->add_option("--rig", a->rig,
                    "Camera rig: vrfolding (4-view ring at 640x480), scanner (2064x1544), or a rig "
                    "JSON file (schemas/rig.schema.json); a --print-config file works too")
          ->capture_default_str();
  CLI::Option* lights = r->add_option("--lights", a->lights,
                                      "Lights and materials: default, or a lights JSON file "
                                      "(schemas/lights.schema.json)")
                            ->capture_default_str();
  r->add_option("--config", a->config,
                "A combined rig + lights file, as --print-config writes it "
                "(schemas/render_config.schema.json); replaces --rig and --lights")
      ->excludes(rig_option)
      ->excludes(lights);
  r->add_option("--out,-o", a->out, "Render store (zarr v2 directory; one group per recording)");
  r->add_option("--format", a->format,
                "zarr: the render store; files: per view rgb.png, mask.png, depth.exr (metres, "
                "float channel Y), depth_mm.png (16-bit millimetres, 0 = none), nocs.exr (half "
                "R,G,B) and a meta.json per frame, for other tools")
      ->capture_default_str()
      ->check(CLI::IsMember({"zarr", "files"}));
  r->add_option("--compression", a->compression,
                "Blosc codec of the zarr store, NAME[:LEVEL] with NAME lz4, lz4hc, zstd, zlib or "
                "blosclz (byte shuffle): lz4:1 is the fastest; zstd:1 writes 16 % fewer bytes for "
                "3x the compression time (docs/BENCHMARKS.md). A resumed group keeps its own")
      ->capture_default_str();
  r->add_option("--backend", a->backend,
                "embree (ray tracing, shadows and textures) or gl (OpenGL 3.3 on OSMesa's "
                "llvmpipe, offscreen; no shadows or textures): the same outputs and store format; "
                "a resumed group keeps its backend (docs/RENDERING.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"embree", "gl"}));
  r->add_option("--depth-noise", a->depth_noise,
                "A depth sensor's noise on a copy of the depth (depth_noisy), from which the "
                "cloud is fused: kinect (structured light) or l515 (time of flight); the exact "
                "depth stays in `depth` (docs/RENDERING.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "kinect", "l515"}));
  r->add_option("--depth-noise-seed", a->depth_noise_seed,
                "Seed of the depth noise (drawn with the video, frame and view)")
      ->capture_default_str();
  r->add_flag("--print-config", a->print_config,
              "Print the rig and lights as one JSON file and exit; edit it and pass it back with "
              "--config (or --rig, --lights)");
  r->add_option("--fps", a->fps, "Frames rendered per second of recording")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 240.0));
  r->add_option("--points", a->points, "Fused point cloud capacity per frame (0 = every pixel)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  r->add_option("--threads", a->threads, "Tracing threads (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  r->add_flag("--cloud-table", a->cloud_table, "Also fuse table points (class 2)");
  r->add_flag("--no-cloud-hands", a->no_cloud_hands, "Do not fuse hand points (classes 3, 4)");
  r->add_flag("--no-shadows", a->no_shadows, "Ignore cast_shadows of the lights");
  r->add_option(
      "--preview", a->preview,
      "PNG contact sheet of the first recording: RGB, depth, mask and NOCS of every "
      "view, labelled, of the frame where the garment spreads widest (or --preview-frame)");
  r->add_option("--preview-frame", a->preview_frame,
                "Which rendered frame the preview shows (0 = the first; -1 = the most spread out)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{-1}, int64_t{1} << 40));
  r->add_flag("--json", a->json, "One JSON line per recording");
  r->footer("Re-running the same command resumes: frames already in the store are skipped.");
  auto stores = std::make_shared<std::vector<std::string>>();
  auto compare_json = std::make_shared<bool>(false);
  CLI::App* cmp = r->add_subcommand(
      "compare",
      "How closely two render stores agree on the recordings both hold (another backend, rig or "
      "build): masks, depth within 1 mm and NOCS on garment pixels both see, RGB PSNR");
  cmp->add_option("stores", *stores, "Two render stores")->expected(2)->required();
  cmp->add_flag("--json", *compare_json, "Machine-readable: the figures overall and per recording");
  cmp->callback([stores, compare_json, exit_code] {
    *exit_code = RunRenderCompare((*stores)[0], (*stores)[1], *compare_json);
  });
  r->callback([a, r, exit_code] {
    if (r->got_subcommand("compare")) return;
    *exit_code = RunRender(*a);
  });
  CLI::App* bench = app->get_subcommand("bench");
  auto json = std::make_shared<bool>(false);
  auto frames = std::make_shared<int>(40);
  auto threads = std::make_shared<int>(0);
  CLI::App* b = bench->add_subcommand(
      "render",
      "Frames/s of the full render pipeline (4 x 640x480, all channels, fusion, zarr) "
      "and, in the same run, of tracing alone");
  b->add_option("--frames", *frames, "Frames to render")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  b->add_option("--threads", *threads, "Tracing threads (0 = all cores)")->capture_default_str();
  auto backend = std::make_shared<std::string>("embree");
  b->add_option("--backend", *backend,
                "gl: also run the OpenGL backend's full pipeline on the same frames, and give its "
                "frames/s over Embree's")
      ->capture_default_str()
      ->check(CLI::IsMember({"embree", "gl"}));
  b->add_flag("--json", *json,
              "Machine-readable: fps, ceiling_fps, ratio, width, height, views, threads, "
              "backend_fps, backend_ratio");
  b->callback([json, frames, threads, backend, exit_code] {
    *exit_code = RunBenchRender(*json, *frames, *threads, *backend);
  });
}

}  // namespace vrg
