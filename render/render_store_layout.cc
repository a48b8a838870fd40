#include "render/render_store_layout.h"

#include <string>

#include "core/hand_pose.h"

namespace vrg {

const std::vector<RenderArrayInfo>& RenderStoreArrays() {
  using D = ZarrDtype;
  using A = RenderArray;
  static const std::vector<RenderArrayInfo> kArrays = {
      {A::kRgb, "rgb", "F,V,H,W,3", D::kU1, 0, true, true, "sRGB"},
      {A::kDepth, "depth", "F,V,H,W", D::kF4, 0.0, true, true, "z-depth (m), 0 = no hit"},
      {A::kDepthNoisy, "depth_noisy", "F,V,H,W", D::kF4, 0.0, true, true,
       "only with a depth-noise model: the sensor's z-depth (m), 0 = no return; the cloud's source",
       true},
      {A::kMask, "mask", "F,V,H,W", D::kU1, 0, true, true,
       "0 background, 1 garment, 2 table, 3 left hand, 4 right hand"},
      {A::kNocs, "nocs", "F,V,H,W,3", D::kF2, "NaN", true, true, "NaN off the garment"},
      {A::kPoints, "point_cloud/points", "F,P,3", D::kF4, 0.0, true, false,
       "world (m); the first `count` rows are valid"},
      {A::kPointNocs, "point_cloud/nocs", "F,P,3", D::kF2, "NaN", true, false,
       "NaN for non-garment points"},
      {A::kPointRgb, "point_cloud/rgb", "F,P,3", D::kU1, 0, true, false, "sRGB"},
      {A::kPointCls, "point_cloud/cls", "F,P", D::kU1, 255, true, false,
       "0 garment, 2 table, 3 left hand, 4 right hand; 255 padding"},
      {A::kPointView, "point_cloud/view", "F,P", D::kU1, 255, true, false,
       "view index; 255 padding"},
      {A::kPointCount, "point_cloud/count", "F", D::kI4, 0, true, false, "valid points"},
      {A::kPointViewCounts, "point_cloud/view_counts", "F,V", D::kI4, 0, true, false,
       "valid points per view"},
      {A::kVerts, "mesh/verts", "F,N,3", D::kF4, 0.0, true, false,
       "GT garment vertices (world, m), from the recording"},
      {A::kGrip, "grip_vertex_id", "F,2,8", D::kI4, -1, true, false,
       "left/right grasped vertex ids, -1 padded (`[-1]` = free)"},
      {A::kHandPose, "hand_pose", "F,2,J,8", D::kF4, 0.0, true, false,
       "per joint x y z (m) qw qx qy qz radius (m), world"},
      {A::kHandFlags, "hand_flags", "F,2,J", D::kU1, 0, true, false,
       "bit 0 position valid, 1 orientation valid, 2 tracked, 3 hand active"},
      {A::kTimeNs, "time_ns", "F", D::kI8, 0, true, false,
       "recording time (ns) of each rendered frame"},
      {A::kFrameIndex, "frame_index", "F", D::kI4, -1, true, false,
       "the recording's frame number of each rendered frame; -1 = not rendered yet"},
      {A::kCameraK, "cameras/K", "V,3,3", D::kF4, 0, false, false, "intrinsics (px)"},
      {A::kCamFromWorld, "cameras/cam_from_world", "V,4,4", D::kF4, 0, false, false,
       "row-major extrinsics (m), OpenCV camera"},
      {A::kFaces, "mesh/faces", "T,3", D::kI4, 0, false, false, "triangles (vertex indices)"},
      {A::kMeshNocs, "mesh/nocs", "N,3", D::kF4, 0, false, false, "per-vertex NOCS in [0, 1]"},
      {A::kMeshRest, "mesh/rest", "N,3", D::kF4, 0, false, false,
       "the garment asset's rest positions (m)"},
  };
  return kArrays;
}

const RenderArrayInfo& RenderArrayInfoOf(RenderArray a) {
  return RenderStoreArrays()[static_cast<size_t>(a)];
}

std::vector<int64_t> RenderArrayShape(RenderArray a, const RenderStoreDims& d) {
  std::vector<int64_t> shape;
  const std::string s = RenderArrayInfoOf(a).shape;
  for (size_t i = 0; i < s.size();) {
    const size_t comma = s.find(',', i);
    const std::string dim = s.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
    switch (dim[0]) {
      case 'F':
        shape.push_back(d.frames);
        break;
      case 'V':
        shape.push_back(d.views);
        break;
      case 'H':
        shape.push_back(d.height);
        break;
      case 'W':
        shape.push_back(d.width);
        break;
      case 'P':
        shape.push_back(d.points);
        break;
      case 'N':
        shape.push_back(d.vertices);
        break;
      case 'T':
        shape.push_back(d.triangles);
        break;
      case 'J':
        shape.push_back(kNumHandJoints);
        break;
      default:
        shape.push_back(std::stoll(dim));
    }
    if (comma == std::string::npos) break;
    i = comma + 1;
  }
  return shape;
}

ZarrArraySpec RenderArraySpec(RenderArray a, const RenderStoreDims& d) {
  const RenderArrayInfo& info = RenderArrayInfoOf(a);
  ZarrArraySpec s;
  s.shape = RenderArrayShape(a, d);
  s.chunks = s.shape;
  if (info.per_frame) s.chunks[0] = 1;
  if (info.chunk_per_view) s.chunks[1] = 1;
  s.dtype = info.dtype;
  s.fill_value = info.fill;
  return s;
}

namespace {

std::string Dims(const std::vector<int64_t>& v) {
  std::string s = "(";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + ")";
}

}  // namespace

Status CheckRenderArraySpec(RenderArray a, const ZarrArraySpec& on_disk, const RenderStoreDims& d,
                            const std::string& where) {
  const ZarrArraySpec want = RenderArraySpec(a, d);
  const std::string file = where + "/.zarray";
  if (on_disk.dtype != want.dtype)
    return Status::AtField(
        StatusCode::kDataLoss, file, "dtype",
        std::string(ZarrDtypeString(on_disk.dtype)) + ", expected " + ZarrDtypeString(want.dtype));
  if (on_disk.shape != want.shape)
    return Status::AtField(StatusCode::kDataLoss, file, "shape",
                           Dims(on_disk.shape) + ", expected " + Dims(want.shape) + " (" +
                               RenderArrayInfoOf(a).shape + " from the group's attributes)");
  if (on_disk.chunks != want.chunks)
    return Status::AtField(StatusCode::kDataLoss, file, "chunks",
                           Dims(on_disk.chunks) + ", expected " + Dims(want.chunks));
  return Status::Ok();
}

}  // namespace vrg
