// Many procedural garments into one directory: <Category>_<seed, 6 digits>.glb plus a manifest.
// Resumable: a killed batch is re-run with the same options and skips every garment already
// written (files are written atomically, so an existing file is complete).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/status.h"
#include "sim/garment/garment_generator.h"

namespace vrg {

struct GarmentBatchOptions {
  std::vector<Category> categories;  // non-empty, no repeats
  uint64_t seed_begin = 0;           // seeds [seed_begin, seed_end)
  uint64_t seed_end = 1;             // > seed_begin, at most 1,000,000 seeds
  GarmentOptions garment;            // category, seed and overrides are set per garment
  std::string out_dir;

  Status Check() const;
};

struct GarmentBatchResult {
  int64_t made = 0;
  int64_t skipped = 0;  // already present from an earlier run
  std::string manifest_path;
  nlohmann::json ToJson() const;  // made, skipped, manifest
};

// Writes out_dir/batch.json (the generator options; a re-run with other generator options is
// refused, other categories or seeds are fine), the garments, then out_dir/garments.json (file,
// category, seed, vertex_count, triangle_count per garment of this run).
StatusOr<GarmentBatchResult> RunGarmentBatch(const GarmentBatchOptions& options,
                                             const ProgressReporter::Options& progress = {});

}  // namespace vrg
