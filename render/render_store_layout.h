// The render store's layout (vrg.render/1): every array of a recording's group, with its shape,
// dtype, fill value and meaning, in one table. The writer (render_store.cc) and the readers
// (dataset/) take their names and specs from it; schemas/RENDER_STORE.md documents it, and a test
// keeps the document and the table equal.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "zarr/zarr_store.h"

namespace vrg {

enum class RenderArray {
  // per frame (one chunk per frame; the images one per frame and view)
  kRgb,
  kDepth,
  kDepthNoisy,
  kMask,
  kNocs,
  kPoints,
  kPointNocs,
  kPointRgb,
  kPointCls,
  kPointView,
  kPointCount,
  kPointViewCounts,
  kVerts,
  kGrip,
  kHandPose,
  kHandFlags,
  kTimeNs,
  kFrameIndex,
  // per video (one chunk)
  kCameraK,
  kCamFromWorld,
  kFaces,
  kMeshNocs,
  kMeshRest,
};

// The sizes a shape's letters stand for.
struct RenderStoreDims {
  int64_t frames = 0;     // F: rendered frames
  int64_t views = 0;      // V: cameras
  int64_t height = 0;     // H: image rows
  int64_t width = 0;      // W: image columns
  int64_t points = 0;     // P: fused point cloud capacity
  int64_t vertices = 0;   // N: garment vertices
  int64_t triangles = 0;  // T: garment triangles
};

struct RenderArrayInfo {
  RenderArray id;
  const char* name;   // path in the recording's group, e.g. "point_cloud/points"
  const char* shape;  // dimension letters (RenderStoreDims; J = 26 hand joints) and sizes, "F,P,3"
  ZarrDtype dtype;
  nlohmann::json fill;    // zarr fill_value: what a chunk never written reads as
  bool per_frame;         // chunked by frame; else one chunk holding the whole array
  bool chunk_per_view;    // per frame and view (the images)
  const char* meaning;    // units, frames and special values
  bool optional = false;  // only in groups rendered with a depth-noise model
};

// Every array, in the order schemas/RENDER_STORE.md lists them.
const std::vector<RenderArrayInfo>& RenderStoreArrays();
const RenderArrayInfo& RenderArrayInfoOf(RenderArray a);
inline const char* RenderArrayName(RenderArray a) { return RenderArrayInfoOf(a).name; }
std::vector<int64_t> RenderArrayShape(RenderArray a, const RenderStoreDims& d);
// The array's zarr spec: its shape, its chunks (one per frame, or per frame and view, or the whole
// array), dtype and fill value.
ZarrArraySpec RenderArraySpec(RenderArray a, const RenderStoreDims& d);
// An array read from a store against the table: its shape, chunks and dtype must be what
// RenderArraySpec gives for the group's dims. The error names the array's path (`where`) and the
// field.
Status CheckRenderArraySpec(RenderArray a, const ZarrArraySpec& on_disk, const RenderStoreDims& d,
                            const std::string& where);

}  // namespace vrg
