// The header of a recording (the first record, JSON, schemas/recording.schema.json): everything a
// renderer needs years later to re-create the episode — the full garment asset, the simulator
// parameters, seeds, the table, where the input came from, and who and when.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/rigid3.h"
#include "core/status.h"
#include "sim/model/cloth_sim_options.h"
#include "sim/model/garment_asset.h"

namespace vrg {

struct RecordingHeader {
  uint32_t format_version = 1;
  // Software that wrote the file.
  std::string software_version, git_hash, build_type, compiler, bullet_version;
  std::string episode_id;  // [A-Za-z0-9_-]{1,96}; also the file's base name
  std::string task;        // "flattening" or "folding"
  GarmentAsset garment;    // category = garment.category
  // FNV-1a 64 over the garment's binary arrays (GarmentContentHash); checked on read.
  std::string garment_hash;
  ClothSimOptions sim;
  Rigid3d world_from_canonical;  // the garment's initial placement
  uint64_t seed = 0;             // the episode seed (garment shape and volunteer)
  double frame_rate_hz = 25;     // logged frames per second
  std::string input_source;      // "scripted", "replay", "devices"
  std::vector<std::string> devices;
  std::string pilot_id;          // the volunteer's id ("scripted" for the scripted volunteer)
  std::string wall_clock_start;  // UTC, ISO 8601, e.g. "2026-12-13T12:00:00Z"
  int64_t wall_clock_start_unix_ns = 0;
  int64_t monotonic_anchor_ns = 0;  // monotonic clock at simulated time 0
};

// "vrgarment-recording" in the header's "format" field.
constexpr const char* kRecordingFormatName = "vrgarment-recording";

// FNV-1a 64 (hex) over positions, faces, NOCS, labels and twins.
std::string GarmentContentHash(const GarmentAsset& garment);

nlohmann::json RecordingHeaderToJson(const RecordingHeader& header);
// Errors name `file` and the JSON field, e.g. "x.vrgrec: field 'garment.faces[12]': ...".
StatusOr<RecordingHeader> RecordingHeaderFromJson(const nlohmann::json& j, const std::string& file);

nlohmann::json ClothSimOptionsToJson(const ClothSimOptions& options);
// Every field is required (a recording must not silently take today's defaults).
Status ClothSimOptionsFromJson(const nlohmann::json& j, const std::string& file,
                               const std::string& field, ClothSimOptions* options);

// Whether `name` is safe as a file name component: [A-Za-z0-9_-], 1-96 characters.
bool IsSafeName(const std::string& name);

}  // namespace vrg
