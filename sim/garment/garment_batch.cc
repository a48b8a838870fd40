#include "sim/garment/garment_batch.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "core/file_util.h"
#include "core/options.h"
#include "sim/garment/garment_gltf.h"

namespace vrg {
namespace {

std::string GarmentFileName(Category c, uint64_t seed) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s_%06llu.glb", CategoryName(c),
                static_cast<unsigned long long>(seed));
  return buf;
}

// What makes two garments with the same category and seed identical: the generator and its
// options. Categories and seed ranges may change between runs (a batch can be extended).
nlohmann::json BatchJson(const GarmentBatchOptions& o) {
  return {{"format", "vrgarment.garment_batch"},
          {"format_version", 1},
          {"generator_version", kGarmentGeneratorVersion},
          {"target_vertices", o.garment.target_vertices},
          {"layer_gap_m", o.garment.layer_gap_m},
          {"gap_ramp_m", o.garment.gap_ramp_m},
          {"smoothing_iterations", o.garment.smoothing_iterations}};
}

}  // namespace

Status GarmentBatchOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(!categories.empty(), "GarmentBatchOptions.categories", "must not be empty"));
  VRG_RETURN_IF_ERROR(CheckOption(
      std::set<Category>(categories.begin(), categories.end()).size() == categories.size(),
      "GarmentBatchOptions.categories", "lists a category twice"));
  VRG_RETURN_IF_ERROR(CheckOption(seed_end > seed_begin && seed_end - seed_begin <= 1000000,
                                  "GarmentBatchOptions.seed_end",
                                  "must be in (seed_begin, seed_begin + 1000000]"));
  VRG_RETURN_IF_ERROR(
      CheckOption(!out_dir.empty(), "GarmentBatchOptions.out_dir", "must not be empty"));
  return garment.Check();
}

StatusOr<GarmentBatchResult> RunGarmentBatch(const GarmentBatchOptions& options,
                                             const ProgressReporter::Options& progress_options) {
  VRG_RETURN_IF_ERROR(options.Check());
  const std::string batch_path = options.out_dir + "/batch.json";
  const nlohmann::json batch = BatchJson(options);
  if (std::filesystem::exists(batch_path)) {
    VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(batch_path));
    const nlohmann::json old = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (old != batch) {
      return Status::InvalidArgument(batch_path +
                                     ": this directory holds a batch made with other "
                                     "options (" +
                                     (old.is_discarded() ? "unreadable" : old.dump()) +
                                     "); use another output directory");
    }
  } else {
    VRG_RETURN_IF_ERROR(WriteFileAtomic(batch_path, batch.dump(2) + "\n"));
  }

  GarmentBatchResult result;
  nlohmann::json garments = nlohmann::json::array();
  const int64_t total = static_cast<int64_t>(options.categories.size()) *
                        static_cast<int64_t>(options.seed_end - options.seed_begin);
  ProgressReporter progress("garment batch", total, "garments", progress_options);
  for (Category c : options.categories) {
    for (uint64_t seed = options.seed_begin; seed < options.seed_end; ++seed) {
      const std::string name = GarmentFileName(c, seed);
      const std::string path = options.out_dir + "/" + name;
      GarmentAsset g;
      bool reuse = false;
      if (std::filesystem::exists(path)) {
        StatusOr<GarmentAsset> old = ReadGarmentGlb(path);
        reuse = old.ok() && old->category == c && old->seed == seed;
        if (reuse) g = std::move(old).value();
      }
      if (reuse) {
        ++result.skipped;
      } else {
        GarmentOptions o = options.garment;
        o.category = c;
        o.seed = seed;
        VRG_ASSIGN_OR_RETURN(g, MakeProceduralGarment(o));
        VRG_RETURN_IF_ERROR(WriteGarmentGlb(g, path));
        ++result.made;
      }
      garments.push_back({{"file", name},
                          {"category", CategoryName(c)},
                          {"seed", seed},
                          {"vertex_count", g.vertex_count()},
                          {"triangle_count", g.triangle_count()}});
      progress.Advance();
    }
  }
  progress.Finish();
  result.manifest_path = options.out_dir + "/garments.json";
  nlohmann::json categories = nlohmann::json::array();
  for (Category c : options.categories) categories.push_back(CategoryName(c));
  const nlohmann::json manifest = {{"format", "vrgarment.garment_set"},
                                   {"format_version", 1},
                                   {"options", batch},
                                   {"categories", categories},
                                   {"seed_begin", options.seed_begin},
                                   {"seed_end", options.seed_end},
                                   {"garments", garments}};
  VRG_RETURN_IF_ERROR(WriteFileAtomic(result.manifest_path, manifest.dump(2) + "\n"));
  return result;
}

nlohmann::json GarmentBatchResult::ToJson() const {
  return {{"made", made}, {"skipped", skipped}, {"manifest", manifest_path}};
}

}  // namespace vrg
