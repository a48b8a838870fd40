#include "render/render_store.h"

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/build_info.h"
#include "core/file_util.h"
#include "core/options.h"
#include "core/time.h"
#include "image/png.h"
#include "recording/recording_reader.h"
#include "render/image_files.h"
#include "render/render_store_layout.h"

namespace vrg {

Status RenderJobOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(fps > 0 && fps <= 240, "RenderJobOptions.fps", "must be in (0, 240]"));
  VRG_RETURN_IF_ERROR(CheckOption(fusion.max_points >= 0 && fusion.max_points <= 10'000'000,
                                  "RenderJobOptions.fusion.max_points", "must be in [0, 1e7]"));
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

// The specs of a group's arrays (render/render_store_layout.h), by RenderArray.
struct Arrays {
  std::vector<ZarrArraySpec> specs;
  const ZarrArraySpec& operator[](RenderArray id) const { return specs[static_cast<size_t>(id)]; }
};

Arrays MakeSpecs(const RenderStoreDims& d) {
  Arrays a;
  for (const RenderArrayInfo& info : RenderStoreArrays())
    a.specs.push_back(RenderArraySpec(info.id, d));
  return a;
}

// One chunk of array `id` in group `g` ("EPISODE/").
Status Put(const ZarrStore& store, const std::string& g, const Arrays& a, RenderArray id,
           const std::vector<int64_t>& index, const void* data, size_t bytes) {
  return store.WriteChunk(g + RenderArrayName(id), a[id], index, data, bytes);
}

void ToHalf(const float* src, size_t n, std::vector<uint16_t>* dst) {
  dst->resize(n);
  FloatsToHalves(src, n, dst->data());
}

// Row-major 4x4 of a rigid transform.
std::array<float, 16> Matrix4(const Rigid3d& t) {
  double r[9];
  RotationToMatrix(t.rotation, r);
  return {static_cast<float>(r[0]),
          static_cast<float>(r[1]),
          static_cast<float>(r[2]),
          static_cast<float>(t.translation.x),
          static_cast<float>(r[3]),
          static_cast<float>(r[4]),
          static_cast<float>(r[5]),
          static_cast<float>(t.translation.y),
          static_cast<float>(r[6]),
          static_cast<float>(r[7]),
          static_cast<float>(r[8]),
          static_cast<float>(t.translation.z),
          0,
          0,
          0,
          1};
}

Status WritePreview(const std::string& path, const std::vector<ViewImages>& views) {
  if (views.empty()) return Status::Ok();
  const int w = views[0].width / 2, h = views[0].height / 2;
  const int W = 4 * w, H = static_cast<int>(views.size()) * h;
  std::vector<uint8_t> sheet(static_cast<size_t>(W) * H * 3, 40);
  static const uint8_t kPalette[5][3] = {
      {0, 0, 0}, {60, 200, 60}, {170, 160, 140}, {80, 120, 230}, {230, 80, 80}};
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewImages& img = views[v];
    float dmin = INFINITY, dmax = 0;
    for (float d : img.depth) {
      if (d > 0) dmin = std::min(dmin, d), dmax = std::max(dmax, d);
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t src = static_cast<size_t>(2 * y) * img.width + 2 * x;
        const size_t row = static_cast<size_t>(v * h + y) * W;
        uint8_t* out[4] = {&sheet[3 * (row + x)], &sheet[3 * (row + w + x)],
                           &sheet[3 * (row + 2 * w + x)], &sheet[3 * (row + 3 * w + x)]};
        for (int c = 0; c < 3; ++c) out[0][c] = img.rgb[3 * src + c];
        const float d = img.depth[src];
        const uint8_t g =
            d > 0 && dmax > dmin ? static_cast<uint8_t>(255 - 200 * (d - dmin) / (dmax - dmin)) : 0;
        out[1][0] = out[1][1] = out[1][2] = g;
        for (int c = 0; c < 3; ++c) out[2][c] = kPalette[std::min<int>(img.mask[src], 4)][c];
        const Vec3f nocs = img.Nocs(src);
        for (int c = 0; c < 3; ++c) {
          const float n = nocs[c];
          out[3][c] = std::isfinite(n)
                          ? static_cast<uint8_t>(std::lround(std::clamp(n, 0.f, 1.f) * 255))
                          : 0;
        }
      }
    }
  }
  return WritePngRgb(path, W, H, sheet);
}

}  // namespace

// Buffers for the small per-frame chunks, reused across frames.
struct ChunkScratch {
  std::vector<float> f32;
  std::vector<uint16_t> half;
  std::vector<uint8_t> u8;
  std::vector<int32_t> i32;
};

// The fused cloud's chunks of frame k, padded to P points.
Status WriteCloudChunks(const ZarrStore& store, const std::string& g, const Arrays& a, int64_t k,
                        int64_t P, const FusedCloud& cloud, ChunkScratch* sc) {
  const std::vector<int64_t> idx1 = {k}, idx3 = {k, 0, 0};
  const size_t np = cloud.points.size();
  sc->f32.assign(static_cast<size_t>(P) * 3, 0.f);
  std::memcpy(sc->f32.data(), cloud.points.data(), np * 12);
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kPoints, idx3, sc->f32.data(), sc->f32.size() * 4));
  sc->f32.assign(static_cast<size_t>(P) * 3, std::numeric_limits<float>::quiet_NaN());
  std::memcpy(sc->f32.data(), cloud.nocs.data(), np * 12);
  ToHalf(sc->f32.data(), sc->f32.size(), &sc->half);
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kPointNocs, idx3, sc->half.data(), sc->half.size() * 2));
  sc->u8.assign(static_cast<size_t>(P) * 3, 0);
  std::memcpy(sc->u8.data(), cloud.rgb.data(), np * 3);
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kPointRgb, idx3, sc->u8.data(), sc->u8.size()));
  sc->u8.assign(static_cast<size_t>(P), 255);
  std::memcpy(sc->u8.data(), cloud.cls.data(), np);
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kPointCls, {k, 0}, sc->u8.data(), sc->u8.size()));
  sc->u8.assign(static_cast<size_t>(P), 255);
  std::memcpy(sc->u8.data(), cloud.view.data(), np);
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kPointView, {k, 0}, sc->u8.data(), sc->u8.size()));
  const int32_t count = static_cast<int32_t>(np);
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kPointCount, idx1, &count, 4));
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kPointViewCounts, {k, 0},
                          cloud.view_counts.data(), cloud.view_counts.size() * 4));

  return Status::Ok();
}

// The chunks of frame k copied from the recording: GT mesh, grasped ids, hands, time.
Status WriteRecordingChunks(const ZarrStore& store, const std::string& g, const Arrays& a,
                            int64_t k, int64_t N, const FrameRecord& frame, ChunkScratch* sc) {
  const std::vector<int64_t> idx1 = {k}, idx3 = {k, 0, 0};
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kVerts, idx3, frame.positions.data(), N * 12));
  sc->i32.assign(16, -1);
  for (int hand = 0; hand < 2; ++hand) {
    const std::vector<int32_t>& ids = frame.grip_vertex_ids[hand];
    for (size_t j = 0; j < ids.size() && j < 8; ++j) sc->i32[hand * 8 + j] = ids[j];
  }
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kGrip, idx3, sc->i32.data(), 64));
  sc->f32.assign(2 * kNumHandJoints * 8, 0.f);
  sc->u8.assign(2 * kNumHandJoints, 0);
  for (int hand = 0; hand < 2; ++hand) {
    for (int j = 0; j < kNumHandJoints; ++j) {
      const HandJointPose& jp = frame.hands[hand].joints[j];
      const Vec3d& t = jp.world_from_joint.translation;
      const Quatd& q = jp.world_from_joint.rotation;
      const float vals[8] = {static_cast<float>(t.x), static_cast<float>(t.y),
                             static_cast<float>(t.z), static_cast<float>(q.w),
                             static_cast<float>(q.x), static_cast<float>(q.y),
                             static_cast<float>(q.z), static_cast<float>(jp.radius_m)};
      std::copy(vals, vals + 8, &sc->f32[(hand * kNumHandJoints + j) * 8]);
      sc->u8[hand * kNumHandJoints + j] =
          static_cast<uint8_t>((frame.hands[hand].active ? 8 : 0) | (jp.position_valid ? 1 : 0) |
                               (jp.orientation_valid ? 2 : 0) | (jp.tracked ? 4 : 0));
    }
  }
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kHandPose, {k, 0, 0, 0}, sc->f32.data(), sc->f32.size() * 4));
  VRG_RETURN_IF_ERROR(
      Put(store, g, a, RenderArray::kHandFlags, idx3, sc->u8.data(), sc->u8.size()));
  VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kTimeNs, idx1, &frame.time_ns, 8));
  return Status::Ok();
}

StatusOr<RenderReport> RenderRecording(const std::string& recording_path, const RigConfig& rig,
                                       const LightsConfig& lights_config, const RenderJobOptions& o,
                                       const ZarrStore& store, ProgressReporter* progress) {
  VRG_RETURN_IF_ERROR(o.Check());
  const int64_t wall_start = MonotonicNowNs();
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordingReader> reader,
                       RecordingReader::Open(recording_path));
  const RecordingHeader& h = reader->header();
  RenderReport report;
  report.episode_id = h.episode_id;
  report.group = h.episode_id;  // validated by the header parser: [A-Za-z0-9_-]
  const std::string g = report.group + "/";

  // Frame times -> selection.
  std::vector<int64_t> times;
  VRG_RETURN_IF_ERROR(reader->ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (f) times.push_back(f->time_ns);
    return Status::Ok();
  }));
  const std::vector<int64_t> selected = SelectFrames(times, o.fps);
  if (selected.empty()) return Status::InvalidArgument(recording_path + ": no frames to render");
  report.frames = static_cast<int64_t>(selected.size());

  // Cameras (the ring looks at the garment's first selected frame) and lights, per video.
  VRG_ASSIGN_OR_RETURN(const FrameRecord first, reader->ReadFrame(selected[0]));
  Box3d box;
  for (const Vec3f& p : first.positions) box.Extend(ToDouble(p));
  const uint64_t key = VideoKey(h.episode_id);
  const std::vector<Camera> cameras = ResolveCameras(rig, key, box.Center());
  const std::vector<Light> lights = ResolveLights(lights_config, key);
  for (const Camera& c : cameras) {
    if (c.width != cameras[0].width || c.height != cameras[0].height)
      return Status::InvalidArgument(
          "rig: every camera of a render store must have the same image size");
  }
  const int64_t F = report.frames, V = static_cast<int64_t>(cameras.size());
  const int64_t H = cameras[0].height, W = cameras[0].width;
  const int64_t N = h.garment.vertex_count();
  const int64_t P = o.fusion.max_points > 0 ? o.fusion.max_points : V * H * W;
  RenderStoreDims dims;
  dims.frames = F, dims.views = V, dims.height = H, dims.width = W, dims.points = P;
  dims.vertices = N, dims.triangles = static_cast<int64_t>(h.garment.faces.size());
  Arrays a = MakeSpecs(dims);

  // The group: new, or the same settings (resume), or an error.
  nlohmann::json settings = {{"rig", rig.source},
                             {"lights", lights_config.source},
                             {"fps", o.fps},
                             {"max_points", o.fusion.max_points},
                             {"cloud_hands", o.fusion.include_hands},
                             {"cloud_table", o.fusion.include_table},
                             {"cloud_seed", o.fusion.seed},
                             {"shadows", o.renderer.shadows},
                             {"recording_garment_hash", h.garment_hash},
                             {"recording_episode_id", h.episode_id},
                             {"image_chunks", "frame_view"}};
  const bool files = o.format == RenderFormat::kFiles;
  settings["format"] = files ? "files" : "zarr";
  const std::string group_dir = store.path() + "/" + report.group;
  nlohmann::json existing = nullptr;
  if (files) {
    StatusOr<std::string> text = ReadFileToString(group_dir + "/render.json");
    if (text.ok()) {
      existing = nlohmann::json::parse(*text, nullptr, false);
      if (existing.is_discarded())
        return Status::DataLoss(group_dir + "/render.json: not valid JSON");
    }
  } else {
    VRG_ASSIGN_OR_RETURN(existing, store.ReadAttributes(report.group));
  }
  if (!existing.is_null()) {
    if (!existing.contains("settings") || existing["settings"] != settings) {
      return Status::InvalidArgument(store.path() + "/" + report.group +
                                     ": already rendered with other settings (rig, lights, fps, "
                                     "points or recording); use another --out");
    }
    // Resumed: chunk keys as the arrays have them (older stores nest them with "/").
    if (!files) {
      for (const RenderArrayInfo& info : RenderStoreArrays()) {
        if (!info.per_frame) continue;
        VRG_ASSIGN_OR_RETURN(const ZarrArraySpec on_disk, store.ReadArraySpec(g + info.name));
        a.specs[static_cast<size_t>(info.id)].separator = on_disk.separator;
      }
    }
  }
  const BuildInfo& b = GetBuildInfo();
  nlohmann::json attrs = {
      {"schema", "vrg.render/1"},
      {"settings", settings},
      {"episode_id", h.episode_id},
      {"task", h.task},
      {"category", CategoryName(h.garment.category)},
      {"seed", h.seed},
      {"recording", recording_path},
      {"video_key", key},
      {"frames", F},
      {"views", V},
      {"width", W},
      {"height", H},
      {"source_frame_indices", selected},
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
  if (files && existing.is_null()) {
    VRG_RETURN_IF_ERROR(WriteFileAtomic(group_dir + "/render.json", attrs.dump(2)));
  } else if (existing.is_null()) {
    VRG_RETURN_IF_ERROR(store.CreateGroup(report.group, attrs));
    for (const char* sub : {"point_cloud", "cameras", "mesh"})
      VRG_RETURN_IF_ERROR(store.CreateGroup(g + sub, nullptr));
    for (const RenderArrayInfo& info : RenderStoreArrays()) {
      if (info.per_frame) VRG_RETURN_IF_ERROR(store.CreateArray(g + info.name, a[info.id]));
    }
    // Per-video arrays, one chunk each.
    auto write_static = [&](RenderArray id, const void* data, size_t bytes) -> Status {
      VRG_RETURN_IF_ERROR(store.CreateArray(g + RenderArrayName(id), a[id]));
      return Put(store, g, a, id, std::vector<int64_t>(a[id].shape.size(), 0), data, bytes);
    };
    std::vector<float> K, T;
    for (const Camera& c : cameras) {
      const float k[9] = {static_cast<float>(c.fx),
                          0,
                          static_cast<float>(c.cx),
                          0,
                          static_cast<float>(c.fy),
                          static_cast<float>(c.cy),
                          0,
                          0,
                          1};
      K.insert(K.end(), k, k + 9);
      const std::array<float, 16> m = Matrix4(c.cam_from_world);
      T.insert(T.end(), m.begin(), m.end());
    }
    VRG_RETURN_IF_ERROR(write_static(RenderArray::kCameraK, K.data(), K.size() * 4));
    VRG_RETURN_IF_ERROR(write_static(RenderArray::kCamFromWorld, T.data(), T.size() * 4));
    std::vector<int32_t> faces;
    for (const auto& f : h.garment.faces) faces.insert(faces.end(), {f[0], f[1], f[2]});
    VRG_RETURN_IF_ERROR(write_static(RenderArray::kFaces, faces.data(), faces.size() * 4));
    VRG_RETURN_IF_ERROR(write_static(RenderArray::kMeshNocs, h.garment.nocs.data(), N * 12));
    VRG_RETURN_IF_ERROR(
        write_static(RenderArray::kMeshRest, h.garment.rest_positions.data(), N * 12));
  }

  RendererOptions renderer_options = o.renderer;
  renderer_options.half_nocs = true;  // what the store keeps (and the EXR files)
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<EmbreeRenderer> renderer,
                       EmbreeRenderer::Create(h.garment, h.sim, renderer_options));
  std::vector<ViewImages> views(static_cast<size_t>(V));
  FusedCloud cloud;
  std::vector<Status> write_status;
  ChunkScratch cloud_scratch, recording_scratch;
  int64_t render_ns = 0, fusion_ns = 0, write_ns = 0;
  for (int64_t k = 0; k < F; ++k) {
    const std::vector<int64_t> idx1 = {k};
    char frame_dir_name[24];
    std::snprintf(frame_dir_name, sizeof(frame_dir_name), "%06lld", static_cast<long long>(k));
    const std::string frame_dir = group_dir + "/" + frame_dir_name;
    const bool done = files ? ReadFileToString(frame_dir + "/meta.json").ok()
                            : store.ChunkExists(g + RenderArrayName(RenderArray::kFrameIndex),
                                                a[RenderArray::kFrameIndex], idx1);
    if (done) {
      ++report.frames_skipped;
      if (progress) progress->Advance();
      continue;
    }
    VRG_ASSIGN_OR_RETURN(const FrameRecord frame, reader->ReadFrame(selected[k]));
    int64_t t0 = MonotonicNowNs();
    VRG_RETURN_IF_ERROR(renderer->SetFrame(frame.positions, frame.hands));
    for (int64_t v = 0; v < V; ++v)
      renderer->Render(cameras[v], lights, lights_config.materials, &views[v]);
    int64_t t1 = MonotonicNowNs();
    render_ns += t1 - t0;
    if (k == 0 && !o.preview_png.empty()) VRG_RETURN_IF_ERROR(WritePreview(o.preview_png, views));

    if (files) {
      nlohmann::json views_meta = nlohmann::json::array();
      for (int64_t v = 0; v < V; ++v) {
        const std::string vd = frame_dir + "/" + cameras[v].name;
        VRG_RETURN_IF_ERROR(WritePng(vd + "/rgb.png", static_cast<int>(W), static_cast<int>(H), 3,
                                     views[v].rgb.data()));
        VRG_RETURN_IF_ERROR(WriteMaskPng(vd + "/mask.png", views[v]));
        VRG_RETURN_IF_ERROR(WriteDepthExr(vd + "/depth.exr", views[v], cameras[v]));
        VRG_RETURN_IF_ERROR(WriteNocsExr(vd + "/nocs.exr", views[v]));
        const std::array<float, 16> m = Matrix4(cameras[v].cam_from_world);
        views_meta.push_back(
            {{"name", cameras[v].name},
             {"K",
              {{cameras[v].fx, 0, cameras[v].cx}, {0, cameras[v].fy, cameras[v].cy}, {0, 0, 1}}},
             {"cam_from_world", m},
             {"width", W},
             {"height", H}});
      }
      const nlohmann::json meta = {{"frame", k},
                                   {"source_frame_index", selected[k]},
                                   {"time_ns", frame.time_ns},
                                   {"left_grip_vertex_id", frame.grip_vertex_ids[0]},
                                   {"right_grip_vertex_id", frame.grip_vertex_ids[1]},
                                   {"views", views_meta}};
      VRG_RETURN_IF_ERROR(WriteFileAtomic(frame_dir + "/meta.json", meta.dump(2), false));  // last
      write_ns += MonotonicNowNs() - t1;
      ++report.frames_rendered;
      if (progress) progress->Advance();
      continue;
    }
    FusionOptions fo = o.fusion;
    fo.seed ^= key;
    // Fusion, then the cloud's chunks, as one task beside the other writes (fusion's serial steps
    // would otherwise hold the second core idle). One job per view and image channel, compressed
    // and written in parallel straight from the view buffers (blosc contexts and the compression
    // scratch are per thread), and one for the recording's chunks (each with scratch reused across
    // frames: fresh multi-megabyte allocations page-fault on every frame, which cost ~4x the whole
    // write on the test VM).
    const size_t pix = static_cast<size_t>(H * W);
    const int64_t jobs = 4 * V + 1;  // the last: the recording's chunks
    write_status.assign(static_cast<size_t>(jobs) + 1, Status::Ok());  // + the cloud task's
    int64_t fusion_frame_ns = 0;
    tbb::task_group cloud_task;
    cloud_task.run([&] {
      const int64_t f0 = MonotonicNowNs();
      FusePointCloud(cameras, views, fo, static_cast<uint64_t>(selected[k]), &cloud);
      fusion_frame_ns = MonotonicNowNs() - f0;
      write_status[jobs] = WriteCloudChunks(store, g, a, k, P, cloud, &cloud_scratch);
    });
    tbb::parallel_for(int64_t{0}, jobs, [&](int64_t j) {
      Status& st = write_status[j];
      if (j == 4 * V) {
        st = WriteRecordingChunks(store, g, a, k, N, frame, &recording_scratch);
        return;
      }
      const int64_t v = j / 4;
      const ViewImages& img = views[v];
      const std::vector<int64_t> i4 = {k, v, 0, 0}, i5 = {k, v, 0, 0, 0};
      switch (j % 4) {
        case 0: {  // the largest job first
          st = Put(store, g, a, RenderArray::kNocs, i5, img.nocs_half.data(), 3 * pix * 2);
          break;
        }
        case 1:
          st = Put(store, g, a, RenderArray::kDepth, i4, img.depth.data(), img.depth.size() * 4);
          break;
        case 2:
          st = Put(store, g, a, RenderArray::kRgb, i5, img.rgb.data(), img.rgb.size());
          break;
        default:
          st = Put(store, g, a, RenderArray::kMask, i4, img.mask.data(), img.mask.size());
      }
    });
    cloud_task.wait();
    for (const Status& st : write_status) VRG_RETURN_IF_ERROR(st);
    const int32_t fi = static_cast<int32_t>(selected[k]);
    VRG_RETURN_IF_ERROR(Put(store, g, a, RenderArray::kFrameIndex, idx1, &fi, 4));  // last
    // The stage's wall time, split so that render + fusion + write is the frame's: fusion's own
    // time, and the rest of the stage.
    fusion_ns += fusion_frame_ns;
    write_ns += MonotonicNowNs() - t1 - fusion_frame_ns;
    ++report.frames_rendered;
    if (progress) progress->Advance();
  }
  attrs["complete"] = true;
  if (files) {
    VRG_RETURN_IF_ERROR(WriteFileAtomic(group_dir + "/render.json", attrs.dump(2)));
  } else {
    VRG_RETURN_IF_ERROR(store.WriteAttributes(report.group, attrs));
  }
  report.wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
  if (report.frames_rendered > 0) {
    const double n = static_cast<double>(report.frames_rendered);
    report.render_ms_per_frame = 1e-6 * static_cast<double>(render_ns) / n;
    report.fusion_ms_per_frame = 1e-6 * static_cast<double>(fusion_ns) / n;
    report.write_ms_per_frame = 1e-6 * static_cast<double>(write_ns) / n;
  }
  return report;
}

}  // namespace vrg
