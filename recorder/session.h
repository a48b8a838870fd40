// A recording session over a garment queue (`vrgarment record`): for each queued garment the pilot
// performs the task while an EpisodeRecorder logs it to OUT/<episode_id>.vrgrec. The queue is
// driven by the SessionController; the scripted pilot issues "start recording" before and "save
// and next" after each episode, as a volunteer's gestures would. Resuming is safe: episodes whose
// file is complete are skipped; an incomplete file (a killed session) is kept, renamed to
// <episode_id>.interrupted-N.vrgrec, and the episode is recorded again. Every step is appended to
// OUT/session.jsonl.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "recorder/episode_recorder.h"
#include "recorder/live_episode.h"
#include "sim/episodes/volunteer.h"

namespace vrg {

struct QueueItem {
  Category category = Category::kTshirt;
  uint64_t seed = 0;
  std::string asset_path;  // empty: a procedural garment from (category, seed)
};

struct SessionOptions {
  Task task = Task::kFolding;
  std::vector<QueueItem> queue;
  std::string out_dir;
  // Who drives the hands: "scripted" (the scripted volunteer, as fast as the CPU allows),
  // "bridge:udp://HOST:PORT" (a person, or a sender, through the pose bridge, schemas/BRIDGE.md:
  // live episodes in real time, recorder/live_episode.h; every datagram is also logged raw to
  // OUT_DIR/session.vrgraw, or session-2.vrgraw, ... if that exists) or "replay:FILE.vrgraw" (such
  // a log replayed through the same parsers on a fake clock: as fast as the CPU allows, and
  // deterministic), or "vive+bridge:udp://HOST:PORT" (the bridge's hands with the headset's
  // orientation from a Vive-family IMU over hidapi, devices/vive/imu_headset_source.h; its
  // reports go to the same raw log).
  std::string pilot = "scripted";
  LiveEpisodeOptions live;  // for a live pilot
  // vive+bridge: serve the HID devices from this usbmon capture instead of hidapi (try the driver
  // path without hardware); "" = hidapi.
  std::string hid_capture;
  // Bridge pilots: the wearer's hand size for data gloves against the default glove skeleton
  // (devices/bridge/glove.h); stored in the raw log, so a replay composes the gloves the same way.
  double glove_scale = 1.0;
  std::string pilot_id = "scripted";
  int target_vertices = 2000;  // procedural garments
  double frame_rate_hz = 25;
  // "NAME=VALUE" overrides of the volunteer's and the simulator's options (on top of
  // DefaultEpisodeSimOptions(category, task)) for every episode, see SetVolunteerOption; the
  // simulator values used are stored in each recording's header.
  std::vector<std::string> overrides;
  std::optional<int64_t> wall_clock_unix_ns;  // see EpisodeRecorderOptions
  RecordingWriterOptions writer;
  Status Check() const;
};

struct EpisodeOutcome {
  std::string episode_id, path;
  std::string status;       // "recorded", "skipped" (already complete), "failed"
  std::string error;        // when failed
  std::string moved_aside;  // an incomplete earlier file kept under this name
  int64_t frames = 0;
  uint64_t bytes = 0;
  double wall_s = 0, sim_s = 0;
  double writer_ms_per_frame = 0;
  nlohmann::json metrics;  // the episode's metrics (recorded or read back when skipped)
  // episode_id, path, status, error, frames, bytes, wall_s, writer_ms_per_frame, episode_metrics.
  nlohmann::json ToJson() const;
};

// The file-name-safe id: "<task>_<Category>_<seed 6 digits>", with "_<hash 8>" of the garment
// content before the seed for imported assets.
std::string EpisodeId(Task task, const QueueItem& item, const std::string& asset_hash);

// Runs the queue; `on_episode` (may be empty) is called after each episode with its outcome and
// 0-based position. Fails only for problems with the session itself (bad options, unwritable
// folder); a failed episode is reported in its outcome and the session goes on.
StatusOr<std::vector<EpisodeOutcome>> RunSession(
    const SessionOptions& options,
    const std::function<void(const EpisodeOutcome&, int, int)>& on_episode,
    const std::function<void(int64_t)>& on_frame = nullptr);

}  // namespace vrg
