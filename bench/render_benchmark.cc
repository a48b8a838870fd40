#include "bench/render_benchmark.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/time.h"
#include "recording/recording_reader.h"
#include "recording/recording_writer.h"
#include "render/render_store.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/cloth/hand_model.h"
#include "sim/garment/garment_generator.h"

namespace vrg {

namespace {

// `frames` of the garment lying on the table under a standing wave, the hands above it, at 25 Hz.
Status WriteBenchRecording(const std::string& rec, const GarmentAsset& garment,
                           const ClothSimOptions& sim, const Rigid3d& place, int frames) {
  RecordingHeader h;
  h.episode_id = "bench";
  h.task = "folding";
  h.garment = garment;
  h.sim = sim;
  VRG_ASSIGN_OR_RETURN(auto w, RecordingWriter::Create(rec, h, {}));
  for (int i = 0; i < frames; ++i) {
    FrameRecord f;
    f.time_ns = 40'000'000LL * i;
    const double phase = 0.1 * i;
    for (const Vec3f& p : garment.rest_positions) {
      Vec3d x = place * ToDouble(p);
      x.y += 0.04 * std::sin(5 * x.x + phase) * std::cos(4 * x.z);
      f.positions.push_back(ToFloat(x));
    }
    for (int s = 0; s < 2; ++s) {
      Rigid3d wrist;
      wrist.translation = {s == 0 ? -0.25 : 0.25, sim.table_top_m + 0.15, 0.05 * std::sin(phase)};
      f.hands[s] = MakeScriptedHand(static_cast<HandSide>(s), wrist, 0.03, f.time_ns);
    }
    f.grip_vertex_ids = {std::vector<int32_t>{-1}, std::vector<int32_t>{-1}};
    f.events_json = "[]";
    VRG_RETURN_IF_ERROR(w->AppendFrame(f));
  }
  VRG_RETURN_IF_ERROR(w->Close(nullptr));
  return Status::Ok();
}

// The frames' refit and primary rays only, on a renderer of its own each time, gone before the
// full pipeline runs (its device's threads must not compete with it): seconds, and the
// renderer's thread count into `threads`.
StatusOr<double> TraceOnly(const GarmentAsset& garment, const ClothSimOptions& sim,
                           const RendererOptions& options, const std::vector<FrameRecord>& frames,
                           const std::vector<Camera>& cams, int* threads) {
  std::vector<float> depth;
  VRG_ASSIGN_OR_RETURN(auto renderer, EmbreeRenderer::Create(garment, sim, options));
  *threads = renderer->threads();
  const int64_t t1 = MonotonicNowNs();
  for (const FrameRecord& f : frames) {
    VRG_RETURN_IF_ERROR(renderer->SetFrame(f.positions, f.hands));
    for (const Camera& c : cams) renderer->TraceOnly(c, &depth);
  }
  return NsToSeconds(MonotonicNowNs() - t1);
}

}  // namespace

StatusOr<RenderBenchmarkResult> RunRenderBenchmark(int frames, int threads,
                                                   const std::string& backend,
                                                   const ViewRendererFactory& factory) {
  GarmentOptions go;  // Tshirt, seed 0, 2000 vertices
  VRG_ASSIGN_OR_RETURN(const GarmentAsset garment, MakeProceduralGarment(go));
  const ClothSimOptions sim = DefaultClothSimOptions(garment.category);
  VRG_ASSIGN_OR_RETURN(const SimModel model, CompileSimModel(garment, sim));
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir =
      std::string(tmp ? tmp : "/tmp") + "/vrg_render_bench_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string rec = dir + "/bench.vrgrec";
  VRG_RETURN_IF_ERROR(WriteBenchRecording(rec, garment, sim, FlatOnTable(model, 0.01), frames));
  VRG_ASSIGN_OR_RETURN(const RigConfig rig, LoadRig("vrfolding"));
  VRG_ASSIGN_OR_RETURN(const LightsConfig lights, LoadLights("default"));
  RenderJobOptions o;
  o.fps = 25;
  o.renderer.threads = threads;
  // The ceiling on the same frames: refit + primary rays only, traced once before and once after
  // the full pipeline, so that the machine's drift during the run (shared, noisy VMs) biases the
  // ratio less.
  VRG_ASSIGN_OR_RETURN(auto reader, RecordingReader::Open(rec));
  VRG_ASSIGN_OR_RETURN(const FrameRecord first, reader->ReadFrame(0));
  Box3d box;
  for (const Vec3f& p : first.positions) box.Extend(ToDouble(p));
  const std::vector<Camera> cams = ResolveCameras(rig, VideoKey("bench"), box.Center());
  std::vector<FrameRecord> loaded;
  for (int i = 0; i < frames; ++i) {
    VRG_ASSIGN_OR_RETURN(FrameRecord f, reader->ReadFrame(i));
    loaded.push_back(std::move(f));
  }
  int renderer_threads = 0;
  VRG_ASSIGN_OR_RETURN(const double trace_before_s,
                       TraceOnly(garment, sim, o.renderer, loaded, cams, &renderer_threads));
  VRG_ASSIGN_OR_RETURN(const ZarrStore store, ZarrStore::Open(dir + "/store.zarr"));
  const int64_t t0 = MonotonicNowNs();
  VRG_ASSIGN_OR_RETURN(const RenderReport report,
                       RenderRecording(rec, rig, lights, o, store, nullptr));
  const double full_s = NsToSeconds(MonotonicNowNs() - t0);
  VRG_ASSIGN_OR_RETURN(const double trace_after_s,
                       TraceOnly(garment, sim, o.renderer, loaded, cams, &renderer_threads));
  const double trace_s = 0.5 * (trace_before_s + trace_after_s);
  RenderBenchmarkResult r;
  if (factory) {
    RenderJobOptions other = o;
    other.backend = backend;
    other.renderer_factory = factory;
    VRG_ASSIGN_OR_RETURN(const ZarrStore store2,
                         ZarrStore::Open(dir + "/store_" + backend + ".zarr"));
    const int64_t b0 = MonotonicNowNs();
    VRG_ASSIGN_OR_RETURN(const RenderReport rb,
                         RenderRecording(rec, rig, lights, other, store2, nullptr));
    r.backend = backend;
    r.backend_fps = frames / NsToSeconds(MonotonicNowNs() - b0);
    r.backend_ratio = r.backend_fps / (frames / full_s);
    r.backend_render_ms = rb.render_ms_per_frame;
  }
  std::filesystem::remove_all(dir);

  r.width = cams[0].width;
  r.height = cams[0].height;
  r.views = static_cast<int>(cams.size());
  r.threads = renderer_threads;
  r.frames = frames;
  r.fps = frames / full_s;
  r.ceiling_fps = frames / trace_s;
  r.ratio = r.fps / r.ceiling_fps;
  r.render_ms = report.render_ms_per_frame;
  r.fusion_ms = report.fusion_ms_per_frame;
  r.write_ms = report.write_ms_per_frame;
  return r;
}

nlohmann::json RenderBenchmarkResult::ToJson() const {
  return {{"fps", fps},
          {"ceiling_fps", ceiling_fps},
          {"ratio", ratio},
          {"width", width},
          {"height", height},
          {"views", views},
          {"threads", threads},
          {"frames", frames},
          {"render_ms", render_ms},
          {"fusion_ms", fusion_ms},
          {"write_ms", write_ms},
          {"backend", backend},
          {"backend_fps", backend_fps},
          {"backend_ratio", backend_ratio},
          {"backend_render_ms", backend_render_ms}};
}

}  // namespace vrg
