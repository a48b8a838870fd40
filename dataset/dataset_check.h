// `vrgarment dataset info|check`: what an exported VR-Folding dataset holds, and whether every
// frame meets the layout and the loader's constraints (docs/DATASET.md), with messages naming the
// sample and the array or attribute.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "dataset/vrfolding_export.h"
#include "sim/model/self_intersection.h"

namespace vrg {

struct CategoryInfo {
  int64_t frames = 0, videos = 0, instances = 0;
  int64_t min_points = 0, max_points = 0;
  double mean_points = 0;
  // With `check`: the ground-truth mesh's exact self-intersection statistic over each video's
  // frames (sim/model/self_intersection.h), by video id.
  std::map<std::string, SelfIntersectionTrack> video_intersections;
};

struct DatasetReport {
  std::map<std::string, CategoryInfo> categories;
  std::vector<std::string> problems;  // empty = passes
  bool ok() const { return problems.empty(); }
};

// `check` = false: counts only (fast); true: reads every array, checks every rule and counts each
// frame's intersecting edges (~4 ms a frame for a 2,000-vertex garment).
StatusOr<DatasetReport> InspectDataset(const std::string& dataset, bool check,
                                       const ExportOptions& constraints = ExportOptions());
nlohmann::json DatasetReportJson(const DatasetReport& r);

}  // namespace vrg
