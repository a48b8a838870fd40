// The tracker interface of the validation stage and the built-in trackers: what a tracker sees
// of a video's frames and what it returns.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/vec.h"

namespace vrg {

// One frame of a video, as the tracker sees it.
struct TrackFrame {
  std::vector<Vec3f> points;                // the 4000 input points (task space, m)
  std::vector<Vec3f> gt_nocs;               // their GT NOCS
  std::vector<Vec3f> gt_surface;            // the 6000 surface samples at this frame (task space)
  std::vector<std::array<uint8_t, 3>> rgb;  // the input points' colours
};

// What a tracker returns for frame t+1.
struct TrackPrediction {
  std::vector<Vec3f> nocs;     // per input point
  std::vector<Vec3f> surface;  // task-space position of each query NOCS point
};

class Tracker {
 public:
  virtual ~Tracker() = default;
  // First frame of a video: its frame, and the query NOCS points (GT surface NOCS, or perturbed).
  // The instance's canonical mesh (NOCS vertices, triangles), known to category-level trackers;
  // called before Init.
  virtual void SetCanonicalMesh(const std::vector<Vec3f>& nocs_vertices,
                                const std::vector<int32_t>& faces) {}
  virtual void Init(const TrackFrame& first, const std::vector<Vec3f>& first_nocs,
                    const std::vector<Vec3f>& query_nocs) = 0;
  // Frame t+1 (GT fields empty except for the oracle).
  virtual TrackPrediction Track(const TrackFrame& next) = 0;
};

// "oracle": GT as prediction (all distances 0 in GT-init mode): checks the data itself.
// "knn": NOCS propagated frame to frame (each new point takes the predicted NOCS of its nearest
// point in the previous frame), and each query NOCS point placed at the mean position of the 4
// new points whose NOCS are nearest (a CPU baseline, not GarmentTracking's network).
// "mesh": the canonical mesh deformed to the points (validation/mesh_tracker.h): NOCS-based
// correspondences on the first frame, then per frame a damped constant-velocity prediction and up
// to 6 rounds of closest-point correspondences, each solved with an as-rigid-as-possible
// regulariser so occluded parts follow; NOCS travel through the mesh. Level with "knn" on folding,
// worse on a fling (docs/VALIDATION.md).
std::unique_ptr<Tracker> MakeTracker(const std::string& name);

}  // namespace vrg
