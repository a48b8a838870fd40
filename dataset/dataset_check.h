// `vrgarment dataset info|check`: what an exported VR-Folding dataset holds, and whether every
// frame meets the layout and the loader's constraints (docs/DATASET.md), with messages naming the
// sample and the array or attribute.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/vec.h"
#include "dataset/vrfolding_export.h"
#include "sim/model/self_intersection.h"

namespace vrg {

struct CategoryInfo {
  int64_t frames = 0, videos = 0, instances = 0;
  int64_t min_points = 0, max_points = 0;
  double mean_points = 0;
  // The shape the category's NOCS is defined on: "worn", or "flat" (exports made before worn
  // shapes, which have no attribute).
  std::string nocs_shape = "flat";
  // With `check`: the union of the instances' mesh NOCS (first sample of each instance), and per
  // instance the fraction of its winding-number volume's voxels inside the garment (> 0.5).
  Box3d nocs_extent;
  std::map<std::string, double> volume_inside;
  // With `check`: the ground-truth mesh's exact self-intersection statistic over each video's
  // frames (sim/model/self_intersection.h), by video id.
  std::map<std::string, SelfIntersectionTrack> video_intersections;
};

struct DatasetReport {
  std::map<std::string, CategoryInfo> categories;
  std::vector<std::string> problems;  // empty = passes
  // Valid but degenerate data: a NOCS axis spanning < 2 % of the largest, an empty volume.
  std::vector<std::string> warnings;
  bool ok() const { return problems.empty(); }
};

// `check` = false: counts only (fast); true: reads every array, checks every rule and counts each
// frame's intersecting edges (~4 ms a frame for a 2,000-vertex garment).
StatusOr<DatasetReport> InspectDataset(const std::string& dataset, bool check,
                                       const ExportOptions& constraints = ExportOptions());
nlohmann::json DatasetReportJson(const DatasetReport& r);

}  // namespace vrg
