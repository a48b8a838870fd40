#include <cstdio>

#include "core/file_util.h"
#include "image/png.h"
#include "render/image_files.h"
#include "render/render_sink.h"

namespace vrg {
namespace {

// OUT/<episode>/<frame 6d>/<view>/{rgb.png, mask.png, depth.exr, depth_mm.png,
// nocs.exr}, then the frame's
// meta.json (its completion mark); the settings in OUT/<episode>/render.json.
class FilesRenderSink : public RenderSink {
 public:
  FilesRenderSink(const std::string& out_dir, const RenderVideo& video)
      : video_(video), group_dir_(out_dir + "/" + video.group) {}

  StatusOr<nlohmann::json> ExistingAttributes() const override {
    StatusOr<std::string> text = ReadFileToString(group_dir_ + "/render.json");
    if (!text.ok()) return nlohmann::json(nullptr);
    nlohmann::json existing = nlohmann::json::parse(*text, nullptr, false);
    if (existing.is_discarded())
      return Status::DataLoss(group_dir_ + "/render.json: not valid JSON");
    return existing;
  }

  Status Create(const nlohmann::json& attrs) override { return Finish(attrs); }

  bool FrameDone(int64_t k) const override {
    return ReadFileToString(FrameDir(k) + "/meta.json").ok();
  }

  Status WriteFrame(const RenderedFrame& f, int64_t* fusion_ns) override;

  Status Finish(const nlohmann::json& attrs) override {
    return WriteFileAtomic(group_dir_ + "/render.json", attrs.dump(2));
  }

 private:
  std::string FrameDir(int64_t k) const {
    char name[24];
    std::snprintf(name, sizeof(name), "%06lld", static_cast<long long>(k));
    return group_dir_ + "/" + name;
  }

  const RenderVideo& video_;
  const std::string group_dir_;
};

Status FilesRenderSink::WriteFrame(const RenderedFrame& f, int64_t* fusion_ns) {
  *fusion_ns = 0;
  const std::vector<Camera>& cameras = video_.cameras;
  const std::vector<ViewImages>& views = *f.views;
  const int64_t W = video_.dims.width, H = video_.dims.height;
  const std::string frame_dir = FrameDir(f.k);
  nlohmann::json views_meta = nlohmann::json::array();
  for (size_t v = 0; v < cameras.size(); ++v) {
    const std::string vd = frame_dir + "/" + cameras[v].name;
    VRG_RETURN_IF_ERROR(WritePng(vd + "/rgb.png", static_cast<int>(W), static_cast<int>(H), 3,
                                 views[v].rgb.data()));
    VRG_RETURN_IF_ERROR(WriteMaskPng(vd + "/mask.png", views[v]));
    VRG_RETURN_IF_ERROR(WriteDepthExr(vd + "/depth.exr", views[v], cameras[v]));
    VRG_RETURN_IF_ERROR(WriteDepthPng(vd + "/depth_mm.png", views[v]));
    if (!views[v].depth_noisy.empty()) {
      ViewImages sensor;  // the noisy depth through the same writers
      sensor.width = views[v].width, sensor.height = views[v].height;
      sensor.depth = views[v].depth_noisy;
      VRG_RETURN_IF_ERROR(WriteDepthExr(vd + "/depth_noisy.exr", sensor, cameras[v]));
      VRG_RETURN_IF_ERROR(WriteDepthPng(vd + "/depth_noisy_mm.png", sensor));
    }
    VRG_RETURN_IF_ERROR(WriteNocsExr(vd + "/nocs.exr", views[v]));
    const std::array<float, 16> m = Matrix4(cameras[v].cam_from_world);
    views_meta.push_back(
        {{"name", cameras[v].name},
         {"K", {{cameras[v].fx, 0, cameras[v].cx}, {0, cameras[v].fy, cameras[v].cy}, {0, 0, 1}}},
         {"cam_from_world", m},
         {"width", W},
         {"height", H}});
  }
  const FrameRecord& frame = *f.frame;
  const nlohmann::json meta = {{"frame", f.k},
                               {"source_frame_index", video_.selected[f.k]},
                               {"time_ns", frame.time_ns},
                               {"left_grip_vertex_id", frame.grip_vertex_ids[0]},
                               {"right_grip_vertex_id", frame.grip_vertex_ids[1]},
                               {"views", views_meta}};
  return WriteFileAtomic(frame_dir + "/meta.json", meta.dump(2), false);  // last
}

}  // namespace

std::unique_ptr<RenderSink> MakeFilesRenderSink(const std::string& out_dir,
                                                const RenderVideo& video) {
  return std::make_unique<FilesRenderSink>(out_dir, video);
}

}  // namespace vrg
