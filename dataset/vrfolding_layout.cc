#include "dataset/vrfolding_layout.h"

#include <algorithm>
#include <string>

namespace vrg {

const std::vector<SampleArrayInfo>& VrFoldingSampleArrays() {
  using D = ZarrDtype;
  using A = SampleArray;
  static const std::vector<SampleArrayInfo> kArrays = {
      {A::kPoint, "point_cloud/point", "N,3", D::kF2, "fused 4-view cloud, world metres, y-up"},
      {A::kNocs, "point_cloud/nocs", "N,3", D::kF2, "NOCS per point (NaN for non-garment points)"},
      {A::kRgb, "point_cloud/rgb", "N,3", D::kU1, "sRGB"},
      {A::kCls, "point_cloud/cls", "N", D::kU1,
       "0 = garment; 3, 4 = left, right hand (the loader keeps cls 0)"},
      {A::kSizes, "point_cloud/sizes", "V", D::kI8, "points per view, sums to N"},
      {A::kClothVerts, "mesh/cloth_verts", "Nv,3", D::kF4,
       "GT garment vertices at this frame (world, m)"},
      {A::kClothNocsVerts, "mesh/cloth_nocs_verts", "Nv,3", D::kF4,
       "their NOCS (constant per instance)"},
      {A::kClothFaces, "mesh/cloth_faces_tri", "F,3", D::kI4, "triangles (vertex indices)"},
      {A::kLeftGrip, "grip_vertex_id/left_grip_vertex_id", "k", D::kI4,
       "grasped vertex ids, k <= 8; [-1] when free"},
      {A::kRightGrip, "grip_vertex_id/right_grip_vertex_id", "k", D::kI4,
       "grasped vertex ids, k <= 8; [-1] when free"},
      {A::kLeftHandPos, "hand_pose/left_hand_pos", "26,3", D::kF4,
       "OpenXR joint positions (world, m)"},
      {A::kLeftHandRot, "hand_pose/left_hand_rot", "26,4", D::kF4,
       "joint orientations (w, x, y, z)"},
      {A::kRightHandPos, "hand_pose/right_hand_pos", "26,3", D::kF4,
       "OpenXR joint positions (world, m)"},
      {A::kRightHandRot, "hand_pose/right_hand_rot", "26,4", D::kF4,
       "joint orientations (w, x, y, z)"},
  };
  return kArrays;
}

const SampleArrayInfo& SampleArrayInfoOf(SampleArray a) {
  return VrFoldingSampleArrays()[static_cast<size_t>(a)];
}

int64_t SampleArrayColumns(SampleArray a) {
  const std::string shape = SampleArrayInfoOf(a).shape;
  const size_t comma = shape.find(',');
  return comma == std::string::npos ? -1 : std::stoll(shape.substr(comma + 1));
}

StatusOr<std::string> ReadSampleArray(const ZarrStore& ds, const std::string& sg, SampleArray a,
                                      int64_t* rows) {
  const SampleArrayInfo& info = SampleArrayInfoOf(a);
  const std::string name = sg + "/" + info.name;
  const std::string file = ds.path() + "/" + name + "/.zarray";
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, ds.ReadArraySpec(name));
  if (s.dtype != info.dtype)
    return Status::AtField(
        StatusCode::kDataLoss, file, "dtype",
        std::string(ZarrDtypeString(s.dtype)) + ", expected " + ZarrDtypeString(info.dtype));
  const int64_t cols = SampleArrayColumns(a);
  if (cols < 0 ? s.shape.size() != 1 : (s.shape.size() != 2 || s.shape[1] != cols))
    return Status::AtField(StatusCode::kDataLoss, file, "shape",
                           std::string("expected (") + info.shape + ")");
  for (size_t k = 0; k < s.shape.size(); ++k) {
    if (s.chunks[k] != std::max<int64_t>(s.shape[k], 1))
      return Status::AtField(StatusCode::kDataLoss, file, "chunks",
                             "expected one chunk holding the whole array");
  }
  VRG_ASSIGN_OR_RETURN(std::string bytes,
                       ds.ReadChunk(name, s, std::vector<int64_t>(s.shape.size(), 0)));
  bytes.resize(static_cast<size_t>(s.shape[0]) * std::max<int64_t>(cols, 1) *
               ZarrDtypeSize(s.dtype));
  if (rows) *rows = s.shape[0];
  return bytes;
}

}  // namespace vrg
