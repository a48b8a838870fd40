// `vrgarment recording check` and `recover`: validate every record of a recording, naming the byte
// offset of each problem, and salvage every intact frame of a damaged or unfinished one into a
// new file (the original is never modified).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "recording/recording_reader.h"

namespace vrg {

struct CheckReport {
  bool complete = false;  // footer and trailer present and consistent
  int64_t frames = 0;     // intact frame records
  int64_t inputs = 0;     // intact input records
  uint64_t damaged_bytes = 0;
  std::vector<ScanProblem> problems;  // empty = the file passes
  bool ok() const { return problems.empty(); }
  // ok, complete, frames, inputs, damaged_bytes and problems [{offset, message}].
  nlohmann::json ToJson() const;
};

// Fails (with the offset) only when the file cannot be read as a recording at all: missing, not a
// recording, unsupported version. Everything else is a problem in the report.
StatusOr<CheckReport> CheckRecording(const std::string& path);

struct RecoverReport {
  int64_t frames = 0, inputs = 0;
  int64_t skipped_records = 0;  // intact records whose payload did not decode
  uint64_t damaged_bytes = 0;
  bool had_footer = false;
  nlohmann::json ToJson() const;  // every field by its name
};

// Writes `out_path` (must not exist; written to a temporary name, then renamed) with the header and
// every intact input and frame record of `in_path`, and a fresh footer that says what was
// recovered. Fails if the header itself is damaged.
StatusOr<RecoverReport> RecoverRecording(const std::string& in_path, const std::string& out_path);

}  // namespace vrg
