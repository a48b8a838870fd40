// Fusion of the views of one frame into one labelled point cloud in the world frame (what the
// VR-Folding point_cloud group holds): every hit pixel of the chosen classes back-projected with
// its camera (point = camera centre + z-depth * RayDirection(u, v)), with its NOCS, RGB, class and
// view, then deterministically downsampled to at most max_points (a uniformly random subset drawn
// with the pinned RNG, kept in view/pixel order).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

// Point classes (VR-Folding: 0 = garment, > 0 = other).
enum PointClass : uint8_t {
  kPointGarment = 0,
  kPointTable = 2,
  kPointLeftHand = 3,
  kPointRightHand = 4
};

struct FusionOptions {
  int max_points = 30000;  // 0 = keep all
  bool include_hands = true;
  bool include_table = false;
  uint64_t seed = 0;  // with the frame key, chooses the kept subset
};

struct FusedCloud {
  std::vector<Vec3f> points;  // world, metres, y-up
  std::vector<Vec3f> nocs;    // garment points; NaN for other classes
  std::vector<std::array<uint8_t, 3>> rgb;
  std::vector<uint8_t> cls;
  std::vector<uint8_t> view;
  std::vector<int32_t> view_counts;  // kept points per view (sums to points.size())
  int64_t candidates = 0;            // points before downsampling
  // Scratch kept between frames (fresh multi-megabyte buffers page-fault on every frame).
  std::vector<uint32_t> candidate_pixels;  // every view's candidates, view after view
  std::vector<int64_t> view_offsets;       // first candidate of each view, then the total
  std::vector<uint64_t> drawn;  // one bit per candidate: drawn for the subset (or to drop)
  std::vector<uint32_t> kept;   // indices of the kept candidates, ascending
};

// Points are ordered by view, then row-major pixel order; a downsampled cloud keeps that order.
void FusePointCloud(const std::vector<Camera>& cameras, const std::vector<ViewImages>& views,
                    const FusionOptions& options, uint64_t frame_key, FusedCloud* out);

}  // namespace vrg
