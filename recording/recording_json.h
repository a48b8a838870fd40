// Recordings as JSON, for `vrgarment recording info` and `recording dump`: the summary of a file,
// and input and frame records as one object each (positions in metres, quaternions w, x, y, z).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/hand_pose.h"
#include "core/status.h"
#include "recording/record_format.h"
#include "recording/recording_reader.h"

namespace vrg {

// active, time_ns, wrist {p, q} and the 26 joints {p, q, r, valid, orientation_valid, tracked}.
nlohmann::json HandInputJson(const HandInput& h);

// {"record": "input", substep, time_ns, left, right}.
nlohmann::json InputRecordJson(const InputRecord& in);

// {"record": "frame", index, time_ns, substep, grip vertex ids, events}, and unless `ids_only`
// the vertices (flat x, y, z), both hands and the headset.
nlohmann::json FrameRecordJson(const FrameRecord& f, bool ids_only);

// The names of the `phase` events in a frame's events JSON, in order ("settle", "fold left-right",
// ..., "done"); none when it holds none or is not a JSON array.
std::vector<std::string> PhaseNames(const std::string& events_json);

// The file's summary: format version, episode, task, category, seed, frames, rate, duration
// (first to last frame), vertices, triangles, completeness, size, input, pilot, start time,
// software, the exact self-intersection statistic over every frame (SelfIntersectionTrack) and the
// episode metrics. Reads every frame (~4 ms a frame for a 2,000-vertex garment).
StatusOr<nlohmann::json> RecordingInfoJson(const RecordingReader& r);

}  // namespace vrg
