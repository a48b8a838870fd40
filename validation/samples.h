// A VR-Folding dataset's samples as the validation stage reads them, and GarmentTracking's input
// processing: 8000 garment points sampled (numpy's RandomState(video_id).permutation), one per
// 2.5 mm voxel, 4000 kept; 6000 area-weighted surface samples seeded by the video id.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/vec.h"
#include "validation/tracker.h"
#include "zarr/zarr_store.h"

namespace vrg {

template <typename T>
std::vector<T> AsVector(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// The whole of a one-chunk array; `rows` (may be null) gets its first dimension.
StatusOr<std::string> ReadWholeArray(const ZarrStore& ds, const std::string& name, int64_t* rows);
// The longest edge of a category's summary/cloth_canonical_aabb_union (<f4 (2, 3), checked).
StatusOr<double> CanonicalBoxUnionMaxEdge(const ZarrStore& ds, const std::string& category);
// `rows` float16 x 3 rows as floats.
std::vector<Vec3f> Halves3(const std::string& b, int64_t rows);

// One sample (frame) of the dataset: its garment points and GT mesh.
struct Sample {
  std::vector<Vec3f> points, nocs;  // garment (cls 0) points
  std::vector<std::array<uint8_t, 3>> rgb;
  std::vector<Vec3f> verts, mesh_nocs;
  std::vector<int32_t> faces;
  std::vector<int32_t> grip_ids;  // both hands, without the -1s
  bool grasping = false;
};

StatusOr<Sample> LoadSample(const ZarrStore& ds, const std::string& sample_group);

// 8000 garment points (numpy's RandomState(seed).permutation(n)[:8000]), one per 2.5 mm voxel
// (first in sampled order), 4000 of those (a fresh RandomState(seed)).
Status ProcessPoints(const Sample& s, uint32_t seed, TrackFrame* f, const std::string& where);

struct Barycentric {
  std::vector<int32_t> tri;
  std::vector<Vec3f> w;
};

// 6000 area-weighted samples on the NOCS mesh, seeded by the video id.
Barycentric SampleSurface(const Sample& s, uint64_t seed, int count);
// The samples' positions on a mesh with vertices `v` (the same triangles).
std::vector<Vec3f> Interp(const Barycentric& b, const std::vector<Vec3f>& v,
                          const std::vector<int32_t>& faces);

}  // namespace vrg
