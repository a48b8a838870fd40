#include "render/render_store.h"

#include <sys/resource.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/build_info.h"
#include "core/file_util.h"
#include "core/options.h"
#include "core/time.h"
#include "image/png.h"
#include "recording/recording_reader.h"
#include "render/render_preview.h"
#include "render/render_sink.h"

namespace vrg {

Status RenderJobOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(fps > 0 && fps <= 240, "RenderJobOptions.fps", "must be in (0, 240]"));
  VRG_RETURN_IF_ERROR(CheckOption(fusion.max_points >= 0 && fusion.max_points <= 10'000'000,
                                  "RenderJobOptions.fusion.max_points", "must be in [0, 1e7]"));
  VRG_RETURN_IF_ERROR(codec.Check());
  VRG_RETURN_IF_ERROR(CheckOption(backend == "embree" || renderer_factory,
                                  "RenderJobOptions.backend",
                                  "'" + backend + "' needs its renderer_factory"));
  return renderer.Check();
}

std::vector<int64_t> SelectFrames(const std::vector<int64_t>& times, double fps) {
  std::vector<int64_t> out;
  if (times.empty()) return out;
  const double period_ns = 1e9 / fps;
  int64_t k = 0;
  for (size_t i = 0; i < times.size(); ++i) {
    const double slot = static_cast<double>(times[0]) + static_cast<double>(k) * period_ns;
    if (static_cast<double>(times[i]) + 0.5 >= slot) {
      out.push_back(static_cast<int64_t>(i));
      while (static_cast<double>(times[0]) + static_cast<double>(k) * period_ns <=
             static_cast<double>(times[i]) + 0.5)
        ++k;
    }
  }
  return out;
}

uint64_t VideoKey(const std::string& id) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : id) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

namespace {

// The recording's frames selected at `fps`.
StatusOr<std::vector<int64_t>> SelectRecordingFrames(RecordingReader* reader, double fps,
                                                     const std::string& path) {
  std::vector<int64_t> times;
  VRG_RETURN_IF_ERROR(reader->ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (f) times.push_back(f->time_ns);
    return Status::Ok();
  }));
  std::vector<int64_t> selected = SelectFrames(times, fps);
  if (selected.empty()) return Status::InvalidArgument(path + ": no frames to render");
  return selected;
}

// The video's cameras (the ring looks at the garment's first selected frame), its key and its
// store dimensions.
StatusOr<RenderVideo> SetUpVideo(RecordingReader* reader, std::vector<int64_t> selected,
                                 const RigConfig& rig, const RenderJobOptions& o) {
  const RecordingHeader& h = reader->header();
  RenderVideo v;
  v.header = &h;
  v.group = h.episode_id;  // validated by the header parser: [A-Za-z0-9_-]
  v.selected = std::move(selected);
  VRG_ASSIGN_OR_RETURN(const FrameRecord first, reader->ReadFrame(v.selected[0]));
  Box3d box;
  for (const Vec3f& p : first.positions) box.Extend(ToDouble(p));
  v.key = VideoKey(h.episode_id);
  v.cameras = ResolveCameras(rig, v.key, box.Center());
  for (const Camera& c : v.cameras) {
    if (c.width != v.cameras[0].width || c.height != v.cameras[0].height)
      return Status::InvalidArgument(
          "rig: every camera of a render store must have the same image size");
  }
  RenderStoreDims& d = v.dims;
  d.frames = static_cast<int64_t>(v.selected.size());
  d.views = static_cast<int64_t>(v.cameras.size());
  d.height = v.cameras[0].height, d.width = v.cameras[0].width;
  d.points = o.fusion.max_points > 0 ? o.fusion.max_points : d.views * d.height * d.width;
  d.vertices = h.garment.vertex_count();
  d.triangles = static_cast<int64_t>(h.garment.faces.size());
  v.fusion = o.fusion;
  v.codec = o.codec;
  v.depth_noisy = o.depth_noise.model != DepthNoise::kNone;
  v.fusion.seed ^= v.key;
  return v;
}

// What a resumed render must match.
nlohmann::json RenderSettings(const RecordingHeader& h, const RigConfig& rig,
                              const LightsConfig& lights, const RenderJobOptions& o) {
  nlohmann::json settings = {{"rig", rig.source},
                             {"lights", lights.source},
                             {"fps", o.fps},
                             {"max_points", o.fusion.max_points},
                             {"cloud_hands", o.fusion.include_hands},
                             {"cloud_table", o.fusion.include_table},
                             {"cloud_seed", o.fusion.seed},
                             {"shadows", o.renderer.shadows},
                             {"recording_garment_hash", h.garment_hash},
                             {"recording_episode_id", h.episode_id},
                             {"image_chunks", "frame_view"}};
  if (o.backend != "embree") settings["backend"] = o.backend;
  if (o.depth_noise.model != DepthNoise::kNone) {
    settings["depth_noise"] = {{"model", DepthNoiseName(o.depth_noise.model)},
                               {"seed", o.depth_noise.seed}};
  }
  settings["format"] = o.format == RenderFormat::kFiles ? "files" : "zarr";
  return settings;
}

// The group's attributes (schemas/RENDER_STORE.md), `complete` false.
nlohmann::json GroupAttributes(const RenderVideo& v, const nlohmann::json& settings,
                               const std::string& recording_path) {
  const RecordingHeader& h = *v.header;
  const BuildInfo& b = GetBuildInfo();
  return {{"schema", "vrg.render/1"},
          {"settings", settings},
          {"episode_id", h.episode_id},
          {"task", h.task},
          {"category", CategoryName(h.garment.category)},
          {"seed", h.seed},
          {"recording", recording_path},
          {"video_key", v.key},
          {"frames", v.dims.frames},
          {"views", v.dims.views},
          {"width", v.dims.width},
          {"height", v.dims.height},
          {"source_frame_indices", v.selected},
          {"nocs_shape", NocsShapeName(h.garment.nocs_shape())},
          {"canonical_box",
           {{"min",
             {h.garment.canonical_box.min.x, h.garment.canonical_box.min.y,
              h.garment.canonical_box.min.z}},
            {"max",
             {h.garment.canonical_box.max.x, h.garment.canonical_box.max.y,
              h.garment.canonical_box.max.z}}}},
          {"conventions",
           {{"camera", "opencv"},
            {"world_up", "+y"},
            {"units", "m"},
            {"depth", "z"},
            {"pixel_center", "integer"},
            {"mask", {"background", "garment", "table", "left_hand", "right_hand"}},
            {"point_cls",
             {{"0", "garment"}, {"2", "table"}, {"3", "left_hand"}, {"4", "right_hand"}}}}},
          {"software", {{"version", b.version}, {"git_hash", b.git_hash}, {"embree", "3"}}},
          {"complete", false}};
}

// The views' sensor depth (a noise model's, drawn per video, frame and view), when there is one.
void AddSensorDepth(const DepthNoiseOptions& noise, const RenderVideo& video, int64_t k,
                    std::vector<ViewImages>* views) {
  if (noise.model == DepthNoise::kNone) return;
  tbb::parallel_for(size_t{0}, views->size(), [&](size_t v) {
    const uint64_t key =
        (video.key * 0x9E3779B97F4A7C15ULL) ^ (static_cast<uint64_t>(video.selected[k]) << 8) ^ v;
    ApplyDepthNoise(noise, (*views)[v], key, &(*views)[v].depth_noisy);
  });
}

// A resumed group was rendered with the same backend (groups without `backend` are Embree's).
Status CheckSameBackend(const nlohmann::json& existing, const RenderJobOptions& o,
                        const std::string& group) {
  const nlohmann::json settings = existing.value("settings", nlohmann::json::object());
  const std::string before =
      settings.is_object() ? settings.value("backend", std::string("embree")) : "embree";
  if (before == o.backend) return Status::Ok();
  return Status::InvalidArgument(group + ": rendered with the " + before +
                                 " backend, and this run uses " + o.backend + "; use --backend " +
                                 before + " to resume it, or another --out");
}

// Per-frame wall time by stage, summed over the frames rendered.
struct StageTimes {
  int64_t render_ns = 0, fusion_ns = 0, write_ns = 0;
};

// Renders every frame the sink does not have yet (all views, then the sink's write), then the
// preview.
Status RenderFrames(RecordingReader* reader, const RenderVideo& video,
                    const LightsConfig& lights_config, const RenderJobOptions& o, RenderSink* sink,
                    ProgressReporter* progress, RenderReport* report, StageTimes* times) {
  const RecordingHeader& h = *video.header;
  const std::vector<Light> lights = ResolveLights(lights_config, video.key);
  const Materials materials = ResolveMaterials(lights_config, video.key);
  RendererOptions renderer_options = o.renderer;
  renderer_options.half_nocs = true;  // what the store keeps (and the EXR files)
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViewRenderer> renderer,
                       o.renderer_factory
                           ? o.renderer_factory(h.garment, h.sim, renderer_options)
                           : MakeEmbreeViewRenderer(h.garment, h.sim, renderer_options));
  std::vector<ViewImages> views(video.cameras.size());
  for (int64_t k = 0; k < video.dims.frames; ++k) {
    if (sink->FrameDone(k)) {
      ++report->frames_skipped;
      if (progress) progress->Advance();
      continue;
    }
    VRG_ASSIGN_OR_RETURN(const FrameRecord frame, reader->ReadFrame(video.selected[k]));
    const int64_t t0 = MonotonicNowNs();
    VRG_RETURN_IF_ERROR(renderer->SetFrame(frame.positions, frame.hands));
    for (size_t v = 0; v < views.size(); ++v)
      VRG_RETURN_IF_ERROR(renderer->RenderView(video.cameras[v], lights, materials, &views[v]));
    AddSensorDepth(o.depth_noise, video, k, &views);
    const int64_t t1 = MonotonicNowNs();
    times->render_ns += t1 - t0;
    int64_t fusion_ns = 0;
    VRG_RETURN_IF_ERROR(sink->WriteFrame({k, &frame, &views}, &fusion_ns));
    // The write stage's wall time, split so that render + fusion + write is the frame's.
    times->fusion_ns += fusion_ns;
    times->write_ns += MonotonicNowNs() - t1 - fusion_ns;
    ++report->frames_rendered;
    if (progress) progress->Advance();
  }
  if (o.preview_png.empty()) return Status::Ok();
  // The preview: its frame rendered again (once more per recording, whichever was rendered now).
  VRG_ASSIGN_OR_RETURN(const PreviewPick pick,
                       ChoosePreviewFrame(*reader, video.selected, o.preview_frame));
  VRG_ASSIGN_OR_RETURN(const FrameRecord frame, reader->ReadFrame(video.selected[pick.k]));
  VRG_RETURN_IF_ERROR(renderer->SetFrame(frame.positions, frame.hands));
  for (size_t v = 0; v < views.size(); ++v)
    VRG_RETURN_IF_ERROR(renderer->RenderView(video.cameras[v], lights, materials, &views[v]));
  return WritePreviewSheet(o.preview_png, views, video.cameras, video.group, pick,
                           video.dims.frames);
}

}  // namespace

StatusOr<RenderReport> RenderRecording(const std::string& recording_path, const RigConfig& rig,
                                       const LightsConfig& lights_config, const RenderJobOptions& o,
                                       const ZarrStore& store, ProgressReporter* progress) {
  VRG_RETURN_IF_ERROR(o.Check());
  const int64_t wall_start = MonotonicNowNs();
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordingReader> reader,
                       RecordingReader::Open(recording_path));
  VRG_ASSIGN_OR_RETURN(std::vector<int64_t> selected,
                       SelectRecordingFrames(reader.get(), o.fps, recording_path));
  VRG_ASSIGN_OR_RETURN(const RenderVideo video,
                       SetUpVideo(reader.get(), std::move(selected), rig, o));
  RenderReport report;
  report.episode_id = video.header->episode_id;
  report.group = video.group;
  report.frames = video.dims.frames;
  if (progress) progress->SetTotal(video.dims.frames);
  report.recording_frames = reader->frames();
  report.recording_complete = reader->complete();
  report.recording_damaged_bytes = reader->damaged_bytes();
  const std::unique_ptr<RenderSink> sink = o.format == RenderFormat::kFiles
                                               ? MakeFilesRenderSink(store.path(), video)
                                               : MakeZarrRenderSink(store, video);
  // The group: new, or the same settings (resume), or an error.
  const nlohmann::json settings = RenderSettings(*video.header, rig, lights_config, o);
  VRG_ASSIGN_OR_RETURN(const nlohmann::json existing, sink->ExistingAttributes());
  nlohmann::json attrs = GroupAttributes(video, settings, recording_path);
  attrs["recording_complete"] = reader->complete();
  attrs["drawn"] = DrawnJson(ResolveLights(lights_config, video.key),
                             ResolveMaterials(lights_config, video.key));
  if (existing.is_null()) {
    VRG_RETURN_IF_ERROR(sink->Create(attrs));
  } else {
    VRG_RETURN_IF_ERROR(CheckSameBackend(existing, o, store.path() + "/" + report.group));
    if (!existing.contains("settings") || existing["settings"] != settings) {
      return Status::InvalidArgument(store.path() + "/" + report.group +
                                     ": already rendered with other settings (rig, lights, fps, "
                                     "points or recording); use another --out");
    }
    VRG_RETURN_IF_ERROR(sink->Resume());
  }
  StageTimes times;
  VRG_RETURN_IF_ERROR(
      RenderFrames(reader.get(), video, lights_config, o, sink.get(), progress, &report, &times));
  attrs["complete"] = true;
  VRG_RETURN_IF_ERROR(sink->Finish(attrs));
  report.wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
  report.bytes = DiskBytes(store.path() + "/" + video.group);
  if (report.frames_rendered > 0) {
    const double n = static_cast<double>(report.frames_rendered);
    report.render_ms_per_frame = 1e-6 * static_cast<double>(times.render_ns) / n;
    report.fusion_ms_per_frame = 1e-6 * static_cast<double>(times.fusion_ns) / n;
    report.write_ms_per_frame = 1e-6 * static_cast<double>(times.write_ns) / n;
  }
  return report;
}

nlohmann::json RenderReport::ToJson() const {
  return {{"group", group},
          {"frames", frames},
          {"frames_rendered", frames_rendered},
          {"frames_skipped", frames_skipped},
          {"wall_s", wall_s},
          {"render_ms_per_frame", render_ms_per_frame},
          {"fusion_ms_per_frame", fusion_ms_per_frame},
          {"write_ms_per_frame", write_ms_per_frame},
          {"recording_frames", recording_frames},
          {"recording_complete", recording_complete},
          {"recording_damaged_bytes", recording_damaged_bytes},
          {"bytes", bytes},
          {"bytes_per_frame", bytes_per_frame()}};
}

int64_t EstimateRenderBytes(const RigConfig& rig, const RenderJobOptions& o) {
  int64_t pixels = 0;
  if (rig.ring) {
    pixels = int64_t{rig.ring->views} * rig.ring->intrinsics.width * rig.ring->intrinsics.height;
  } else {
    for (const Camera& c : rig.cameras) pixels += int64_t{c.width} * c.height;
  }
  return 48 * pixels + 40 * int64_t{o.fusion.max_points} + (int64_t{256} << 20);
}

namespace {

// MemAvailable from /proc/meminfo (bytes), or -1.
int64_t AvailableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  int64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return -1;
}

}  // namespace

Status CheckRenderMemory(const RigConfig& rig, const RenderJobOptions& o) {
  const int64_t need = EstimateRenderBytes(rig, o);
  int64_t limit = AvailableMemoryBytes();
  std::string what = "the machine's available memory";
  struct rlimit rl;
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY &&
      (limit < 0 || static_cast<int64_t>(rl.rlim_cur) < limit)) {
    limit = static_cast<int64_t>(rl.rlim_cur);
    what = "the address-space limit (ulimit -v)";
  }
  if (limit < 0 || need <= limit) return Status::Ok();
  auto gib = [](int64_t b) { return FormatNumber(std::round(b / double(1 << 30) * 10) / 10); };
  return Status::InvalidArgument("render: this rig needs about " + gib(need) + " GiB, more than " +
                                 what + " (" + gib(limit) +
                                 " GiB); use smaller images, fewer views or fewer cloud points");
}

}  // namespace vrg
