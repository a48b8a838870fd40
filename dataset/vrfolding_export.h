// Export render stores to the VR-Folding dataset layout that GarmentTracking's loaders read
// (github.com/xiaoxiaoxh/GarmentTracking, its dataset card and loaders; docs/DATASET.md):
//
//   DATASET.zarr/<Category>/samples/<inst 5d>_<Category>_<video 6d>_<frame 6d>/
//       point_cloud/{point <f2 (N,3), nocs <f2 (N,3), rgb |u1 (N,3), cls |u1 (N,), sizes <i8 (V,)}
//       mesh/{cloth_verts <f4, cloth_nocs_verts <f4, cloth_faces_tri <i4}
//       grip_vertex_id/{left_grip_vertex_id, right_grip_vertex_id} <i4 (k,), [-1] when free
//       hand_pose/{left_hand_pos, right_hand_pos} <f4 (26,3), {left,right}_hand_rot <f4 (26,4)
//       .zattrs: video_id "000123", instance_id "00068", sample_id, garment_name, scale, ...
//   DATASET.zarr/<Category>/instances/<inst>/volume/nocs_winding_number_field/128  (128^3)
//   DATASET.zarr/<Category>/summary/{cloth_canonical_aabb_union, cloth_aabb_union} <f4 (2,3)
//
// Instance ids: one per distinct garment (content hash), numbered per category in the order of
// the sorted episode ids that first use it; video ids: one per recording, in sorted episode-id
// order, unique across the category. The mapping is in the root attributes. Frames that do not
// meet the loader's constraints (>= 8000 garment points, >= 4000 distinct 2.5 mm voxels) are left
// out and listed (their videos stay contiguous and time-ordered). The dataset is written to a
// temporary sibling and swapped into place, so a killed export never leaves a half dataset.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/status.h"

namespace vrg {

struct ExportOptions {
  int points = 30000;             // points per frame (subsampled when the store has more); > 0
  int min_garment_points = 8000;  // GarmentTracking samples 8000 garment points
  int min_voxels = 4000;          // ... and keeps 4000 distinct voxels of
  double voxel_m = 0.0025;        // 2.5 mm
  int volume_size = 128;          // winding-number grid
  uint64_t seed = 0;              // subsampling
  Status Check() const;
};

struct ExportReport {
  std::map<std::string, int64_t> frames_per_category, videos_per_category, instances_per_category;
  int64_t frames = 0;
  std::vector<std::string> dropped;  // "<episode> frame <i>: <why>"
  double wall_s = 0;
  uint64_t bytes = 0;             // the dataset on disk
  nlohmann::json ToJson() const;  // every field by its name, and bytes_per_frame
};

// The frames the render groups of `stores` hold (their attributes' `frames`), for progress.
int64_t RenderedFrames(const std::vector<std::string>& stores);

// `stores`: render stores (every complete group in each is exported).
StatusOr<ExportReport> ExportVrFolding(const std::vector<std::string>& stores,
                                       const std::string& out, const ExportOptions& options,
                                       ProgressReporter* progress);

// The loader's constraint quantities for one frame: garment points (cls 0) and the distinct voxels
// of `voxel_m` they occupy (floor of the coordinates, as MinkowskiEngine quantises), computed on
// the points as stored (float16, given as raw halves, 3 per point).
struct LoaderCounts {
  int64_t garment_points = 0, voxels = 0;
};
LoaderCounts CountLoaderPoints(const uint16_t* points_f16, const uint8_t* cls, size_t n,
                               double voxel_m);

// Instance ids of a category of an exported dataset (sorted).
StatusOr<std::vector<std::string>> DatasetInstanceIds(const std::string& dataset,
                                                      const std::string& category);
// Categories present in a dataset.
StatusOr<std::vector<std::string>> DatasetCategories(const std::string& dataset);

}  // namespace vrg
