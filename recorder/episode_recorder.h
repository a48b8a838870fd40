// Records one episode while it is simulated: the SubstepRunner the volunteer (or any pose source)
// drives. Per substep: the hand inputs are rounded to the file's precision (float32) *before* the
// simulator sees them, logged as an input record when they changed, then the cloth is stepped;
// every 1/frame_rate of simulated time a frame record is logged (garment vertices, hands,
// headset, grasped vertex ids, events since the previous frame). Replaying the input records
// therefore reproduces every frame bit for bit (recorder/replay.h).
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/time.h"
#include "recorder/gestures.h"
#include "recording/recording_writer.h"
#include "sim/episodes/volunteer.h"

namespace vrg {

struct EpisodeRecorderOptions {
  std::string path;        // the .vrgrec to create (must not exist)
  std::string episode_id;  // IsSafeName
  std::string task;        // "flattening" | "folding"
  uint64_t seed = 0;
  double frame_rate_hz = 25;  // (0, 240]; VR-Garment logs 25 Hz
  std::string input_source = "scripted";
  std::vector<std::string> devices;
  std::string pilot_id = "scripted";
  // Wall-clock start stored in the header (Unix ns); nullopt = now. Set it (e.g. from
  // SOURCE_DATE_EPOCH) to make two recordings of the same inputs bit-identical.
  std::optional<int64_t> wall_clock_unix_ns;
  // Monotonic clock at simulated time 0 (0 for scripted sessions, which run on simulated time;
  // real-time recordings take the clock's time at Begin()).
  int64_t monotonic_anchor_ns = 0;
  // Pace substeps to `clock` (live sessions); otherwise as fast as possible.
  bool real_time = false;
  RecordingWriterOptions writer;
  GestureOptions gestures;
  Status Check() const;
};

class EpisodeRecorder : public SubstepRunner {
 public:
  // `clock` is used only when options.real_time; may be null otherwise.
  EpisodeRecorder(EpisodeRecorderOptions options, Clock* clock);
  ~EpisodeRecorder() override;

  Status Begin(const SimModel& model, const ClothState& state) override;
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override;
  void Phase(const std::string& name, int64_t time_ns) override;
  // Finish() with the volunteer's metrics.
  Status End(const SimModel& model, const ClothState& state, const EpisodeResult& result) override;

  // Logs the final frame (if not just logged), writes the footer with `episode_metrics`, closes.
  Status Finish(const ClothState& state, const nlohmann::json& episode_metrics);

  int64_t frames() const { return writer_ ? writer_->frames() : 0; }
  int64_t inputs() const { return writer_ ? writer_->inputs() : 0; }
  uint64_t bytes() const { return writer_ ? writer_->bytes() : 0; }
  int64_t writer_busy_ns() const { return writer_ ? writer_->busy_ns() : 0; }
  // Live pilots: the headset pose logged with the following frames (scripted sessions log the
  // scripted pilot's; live ones an invalid pose until this is called).
  void SetHeadset(const HeadsetPose& headset) { headset_ = headset; }
  // A device went away mid-episode (an unplug, `type` "device_lost", `detail` the reason) or came
  // back ("device_reconnected"): an event with the next frame, stamped `clock_ns` in the
  // recording's time base (monotonic_anchor_ns + simulated time; for a real-time recorder that
  // is its clock's own time, so a live source's Poll time goes in as is).
  void DeviceEvent(const std::string& type, const std::string& device, const std::string& detail,
                   int64_t clock_ns);
  // A gap of `duration_ns` in a device's data (device_gap), seen at `clock_ns`; `why` says what.
  void DeviceGap(const std::string& device, int64_t duration_ns, const std::string& why,
                 int64_t clock_ns);
  // The clock time that simulated time `sim_time_ns` stands for in a real-time recording (the
  // clock at Begin() + simulated time: where the pacing holds it); nullopt when not real_time.
  std::optional<int64_t> PacedClockNs(int64_t sim_time_ns) const {
    if (!o_.real_time || !writer_) return std::nullopt;
    return pace_start_ns_ + sim_time_ns;
  }
  // Gesture commands recognised from the hands (live sessions act on them).
  const std::vector<SessionCommand>& commands() const { return commands_; }
  // Called after every logged frame with its index (tests and progress).
  std::function<void(int64_t)> on_frame;

 private:
  Status LogFrame(const ClothState& state);
  void AddEvent(nlohmann::json event);

  EpisodeRecorderOptions o_;
  Clock* clock_;
  const SimModel* model_ = nullptr;
  std::unique_ptr<RecordingWriter> writer_;
  GestureRecognizer gestures_;
  std::vector<SessionCommand> commands_;
  std::string last_packed_hands_, packed_scratch_;
  std::array<HandInput, 2> last_hands_{};
  nlohmann::json pending_events_ = nlohmann::json::array();
  int64_t next_frame_ns_ = 0, last_frame_substep_ = -1;
  std::optional<HeadsetPose> headset_;
  int64_t pace_start_ns_ = 0;
};

// The headset of the scripted pilot: standing at the table's -z edge, eyes 1.05 m above the
// table top, looking at the table's centre.
HeadsetPose ScriptedHeadset(const ClothSimOptions& sim);

// "2026-12-13T12:00:00Z" for Unix ns.
std::string IsoUtc(int64_t unix_ns);

}  // namespace vrg
