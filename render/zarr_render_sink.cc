#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <cstring>
#include <limits>

#include "core/time.h"
#include "render/render_sink.h"

namespace vrg {
namespace {

// The specs of a group's arrays (render/render_store_layout.h), by RenderArray.
struct Arrays {
  std::vector<ZarrArraySpec> specs;
  const ZarrArraySpec& operator[](RenderArray id) const { return specs[static_cast<size_t>(id)]; }
};

Arrays MakeSpecs(const RenderStoreDims& d, const BloscCodec& codec) {
  Arrays a;
  for (const RenderArrayInfo& info : RenderStoreArrays()) {
    a.specs.push_back(RenderArraySpec(info.id, d));
    a.specs.back().codec = codec;
  }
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

// The render store: one group per recording, one chunk per frame and array (per frame and view
// for the images), `frame_index` written last.
class ZarrRenderSink : public RenderSink {
 public:
  ZarrRenderSink(const ZarrStore& store, const RenderVideo& video)
      : store_(store),
        video_(video),
        g_(video.group + "/"),
        a_(MakeSpecs(video.dims, video.codec)) {}

  StatusOr<nlohmann::json> ExistingAttributes() const override {
    return store_.ReadAttributes(video_.group);
  }

  // Chunk keys and codecs as the arrays have them (older stores nest keys with "/").
  Status Resume() override {
    for (const RenderArrayInfo& info : RenderStoreArrays()) {
      if (!info.per_frame || (info.optional && !video_.depth_noisy)) continue;
      VRG_ASSIGN_OR_RETURN(const ZarrArraySpec on_disk, store_.ReadArraySpec(g_ + info.name));
      a_.specs[static_cast<size_t>(info.id)].separator = on_disk.separator;
      // New chunks of a resumed array keep its codec when this writer can use it.
      if (on_disk.codec.Check().ok()) a_.specs[static_cast<size_t>(info.id)].codec = on_disk.codec;
    }
    return Status::Ok();
  }

  Status Create(const nlohmann::json& attrs) override {
    VRG_RETURN_IF_ERROR(store_.CreateGroup(video_.group, attrs));
    for (const char* sub : {"point_cloud", "cameras", "mesh"})
      VRG_RETURN_IF_ERROR(store_.CreateGroup(g_ + sub, nullptr));
    for (const RenderArrayInfo& info : RenderStoreArrays()) {
      if (info.per_frame && (!info.optional || video_.depth_noisy))
        VRG_RETURN_IF_ERROR(store_.CreateArray(g_ + info.name, a_[info.id]));
    }
    return WritePerVideoArrays();
  }

  bool FrameDone(int64_t k) const override {
    return store_.ChunkExists(g_ + RenderArrayName(RenderArray::kFrameIndex),
                              a_[RenderArray::kFrameIndex], {k});
  }

  Status WriteFrame(const RenderedFrame& f, int64_t* fusion_ns) override;

  Status Finish(const nlohmann::json& attrs) override {
    return store_.WriteAttributes(video_.group, attrs);
  }

 private:
  // Per-video arrays, one chunk each: cameras and the garment's constant mesh.
  Status WritePerVideoArrays();

  const ZarrStore& store_;
  const RenderVideo& video_;
  const std::string g_;
  Arrays a_;
  FusedCloud cloud_;
  std::vector<Status> write_status_;
  ChunkScratch cloud_scratch_, recording_scratch_;
};

Status ZarrRenderSink::WritePerVideoArrays() {
  auto write_static = [&](RenderArray id, const void* data, size_t bytes) -> Status {
    VRG_RETURN_IF_ERROR(store_.CreateArray(g_ + RenderArrayName(id), a_[id]));
    return Put(store_, g_, a_, id, std::vector<int64_t>(a_[id].shape.size(), 0), data, bytes);
  };
  std::vector<float> K, T;
  for (const Camera& c : video_.cameras) {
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
  const GarmentAsset& garment = video_.header->garment;
  const int64_t N = video_.dims.vertices;
  VRG_RETURN_IF_ERROR(write_static(RenderArray::kCameraK, K.data(), K.size() * 4));
  VRG_RETURN_IF_ERROR(write_static(RenderArray::kCamFromWorld, T.data(), T.size() * 4));
  std::vector<int32_t> faces;
  for (const auto& f : garment.faces) faces.insert(faces.end(), {f[0], f[1], f[2]});
  VRG_RETURN_IF_ERROR(write_static(RenderArray::kFaces, faces.data(), faces.size() * 4));
  VRG_RETURN_IF_ERROR(write_static(RenderArray::kMeshNocs, garment.nocs.data(), N * 12));
  return write_static(RenderArray::kMeshRest, garment.rest_positions.data(), N * 12);
}

// Fusion, then the cloud's chunks, as one task beside the other writes (fusion's serial steps
// would otherwise hold the second core idle). One job per view and image channel, compressed and
// written in parallel straight from the view buffers (blosc contexts and the compression scratch
// are per thread), and one for the recording's chunks (each with scratch reused across frames:
// fresh multi-megabyte allocations page-fault on every frame, which cost ~4x the whole write on
// the test VM).
Status ZarrRenderSink::WriteFrame(const RenderedFrame& f, int64_t* fusion_ns) {
  const int64_t k = f.k, V = video_.dims.views, P = video_.dims.points, N = video_.dims.vertices;
  const std::vector<ViewImages>& views = *f.views;
  const size_t pix = static_cast<size_t>(video_.dims.height * video_.dims.width);
  const int64_t channels = video_.depth_noisy ? 5 : 4;  // per view
  const int64_t jobs = channels * V + 1;                // the last: the recording's chunks
  write_status_.assign(static_cast<size_t>(jobs) + 1, Status::Ok());  // + the cloud task's
  int64_t fusion_frame_ns = 0;
  tbb::task_group cloud_task;
  cloud_task.run([&] {
    const int64_t f0 = MonotonicNowNs();
    FusePointCloud(video_.cameras, views, video_.fusion, static_cast<uint64_t>(video_.selected[k]),
                   &cloud_);
    fusion_frame_ns = MonotonicNowNs() - f0;
    write_status_[jobs] = WriteCloudChunks(store_, g_, a_, k, P, cloud_, &cloud_scratch_);
  });
  tbb::parallel_for(int64_t{0}, jobs, [&](int64_t j) {
    Status& st = write_status_[j];
    if (j == channels * V) {
      st = WriteRecordingChunks(store_, g_, a_, k, N, *f.frame, &recording_scratch_);
      return;
    }
    const int64_t v = j / channels;
    const ViewImages& img = views[v];
    const std::vector<int64_t> i4 = {k, v, 0, 0}, i5 = {k, v, 0, 0, 0};
    switch (j % channels) {
      case 0: {  // the largest job first
        st = Put(store_, g_, a_, RenderArray::kNocs, i5, img.nocs_half.data(), 3 * pix * 2);
        break;
      }
      case 1:
        st = Put(store_, g_, a_, RenderArray::kDepth, i4, img.depth.data(), img.depth.size() * 4);
        break;
      case 2:
        st = Put(store_, g_, a_, RenderArray::kRgb, i5, img.rgb.data(), img.rgb.size());
        break;
      case 4:
        st = Put(store_, g_, a_, RenderArray::kDepthNoisy, i4, img.depth_noisy.data(),
                 img.depth_noisy.size() * 4);
        break;
      default:
        st = Put(store_, g_, a_, RenderArray::kMask, i4, img.mask.data(), img.mask.size());
    }
  });
  cloud_task.wait();
  for (const Status& st : write_status_) VRG_RETURN_IF_ERROR(st);
  *fusion_ns = fusion_frame_ns;
  const int32_t fi = static_cast<int32_t>(video_.selected[k]);
  return Put(store_, g_, a_, RenderArray::kFrameIndex, {k}, &fi, 4);  // last
}

}  // namespace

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

std::unique_ptr<RenderSink> MakeZarrRenderSink(const ZarrStore& store, const RenderVideo& video) {
  return std::make_unique<ZarrRenderSink>(store, video);
}

}  // namespace vrg
