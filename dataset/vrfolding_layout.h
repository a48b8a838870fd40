// The VR-Folding dataset's layout as GarmentTracking's loader reads it: every array of a sample
// group, with its shape, dtype and meaning, in one table that the exporter, `dataset check` and the
// validation stage take their names and dtypes from; docs/DATASET.md lists it, and a test keeps
// the page and the table equal.
#pragma once

#include <string>
#include <vector>

#include "zarr/zarr_store.h"

namespace vrg {

enum class SampleArray {
  kPoint,
  kNocs,
  kRgb,
  kCls,
  kSizes,
  kClothVerts,
  kClothNocsVerts,
  kClothFaces,
  kLeftGrip,
  kRightGrip,
  kLeftHandPos,
  kLeftHandRot,
  kRightHandPos,
  kRightHandRot,
};

struct SampleArrayInfo {
  SampleArray id;
  const char* name;   // path in the sample group, e.g. "point_cloud/point"
  const char* shape;  // N points, V views, Nv vertices, F triangles, k grasped ids; sizes
  ZarrDtype dtype;
  const char* meaning;  // units, frames and special values
};

// Every array of a sample group, in the order docs/DATASET.md lists them.
const std::vector<SampleArrayInfo>& VrFoldingSampleArrays();
const SampleArrayInfo& SampleArrayInfoOf(SampleArray a);
inline const char* SampleArrayName(SampleArray a) { return SampleArrayInfoOf(a).name; }
// The second dimension of a 2-D array ("N,3" -> 3), or -1 for a 1-D one.
int64_t SampleArrayColumns(SampleArray a);

// A sample array read whole and checked against the table first: its dtype, rank and columns,
// one chunk; `rows` receives its first extent. Errors name the array's path and the field.
StatusOr<std::string> ReadSampleArray(const ZarrStore& ds, const std::string& sample_group,
                                      SampleArray a, int64_t* rows);

// Per category, beside samples/: the instances' volumes and the summaries.
constexpr const char* kVolumeField = "volume/nocs_winding_number_field";  // + "/<grid size>"
constexpr const char* kCanonicalBoxUnion = "summary/cloth_canonical_aabb_union";
constexpr const char* kTaskBoxUnion = "summary/cloth_aabb_union";

}  // namespace vrg
