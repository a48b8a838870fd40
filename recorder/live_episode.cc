#include "recorder/live_episode.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/options.h"

namespace vrg {

Status LiveEpisodeOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(wait_for_data_s > 0, "LiveEpisodeOptions.wait_for_data_s", "must be > 0"));
  VRG_RETURN_IF_ERROR(
      CheckOption(quiet_end_s > 0, "LiveEpisodeOptions.quiet_end_s", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(max_input_lag_s >= 0 && std::isfinite(max_input_lag_s),
                                  "LiveEpisodeOptions.max_input_lag_s", "must be >= 0"));
  VRG_RETURN_IF_ERROR(gestures.Check());
  return CheckOption(max_seconds > 0, "LiveEpisodeOptions.max_seconds", "must be > 0");
}

namespace {

bool ShowingSave(const HandSource& source, const GestureOptions& gestures) {
  const std::array<HandInput, 2>& h = source.hands();
  return CommandForGestures(ClassifyGesture(h[0], gestures), ClassifyGesture(h[1], gestures)) ==
         SessionCommand::kSaveAndNext;
}

// Waits for the pilot's hands: data from within the last quiet_end_s (a stream that is still
// flowing, e.g. into the next episode of a session), or newer. A pilot who just signed "save and
// next" for the previous episode may still hold it: this episode starts once the hands leave that
// gesture, so it is not saved at once too.
Status WaitForHands(const LiveEpisodeOptions& o, HandSource* source, Clock* clock) {
  const int64_t quiet_ns = static_cast<int64_t>(o.quiet_end_s * 1e9);
  const int64_t waiting_since = clock->NowNs();
  const int64_t wait_until = waiting_since + static_cast<int64_t>(o.wait_for_data_s * 1e9);
  for (;;) {
    source->Poll(clock->NowNs());
    if (source->last_data_ns() >= 0 && source->last_data_ns() >= waiting_since - quiet_ns &&
        !ShowingSave(*source, o.gestures)) {
      return Status::Ok();
    }
    if (clock->NowNs() > wait_until) {
      return Status::IoError(source->description() + ": no hand data (other than the save " +
                             "gesture) within " + FormatNumber(o.wait_for_data_s) + " s");
    }
    clock->SleepUntilNs(clock->NowNs() + 2'000'000);
  }
}

// The hands a live source reports: no hands while the garment settles as the volunteer's does
// (0.3 s flat, 1.5 s dropped), then the source's, as of the clock time the cloth stands for, until
// the save gesture, a quiet source or max_seconds. Device notices and the headset go to the
// recorder on the way.
class LivePilot : public Pilot {
 public:
  LivePilot(Task task, const LiveEpisodeOptions& o, const SimModel& model, HandSource* source,
            Clock* clock, EpisodeRecorder* recorder)
      : task_(task),
        model_(model),
        source_(source),
        clock_(clock),
        recorder_(recorder),
        settle_substeps_(
            std::llround((task == Task::kFlattening ? 1.5 : 0.3) / model.options.substep_s)),
        max_substeps_(std::llround(o.max_seconds / model.options.substep_s)),
        quiet_ns_(static_cast<int64_t>(o.quiet_end_s * 1e9)),
        max_lag_ns_(static_cast<int64_t>(o.max_input_lag_s * 1e9)) {}

  StatusOr<PilotTurn> Next(const ClothState& state) override {
    PilotTurn turn;
    if (k_ == 0) {
      episode_start_ns_ = clock_->NowNs();
      turn.phases.push_back(task_ == Task::kFlattening ? "drop" : "settle");
    }
    if (k_ < settle_substeps_) {
      source_->Poll(clock_->NowNs());  // keep the ring drained; the hands wait for the garment
      RecordNotices();
      ++k_;
      return turn;
    }
    if (k_ == settle_substeps_ && !started_) {
      started_ = true;
      own_.coverage_start = Coverage(model_, state.positions());
      own_.key_frame_names.push_back("start");
      own_.key_frames.push_back(state.positions());
      turn.phases.push_back("live");
    }
    return LiveTurn(state, std::move(turn));
  }

  void Finish(const ClothState& state, EpisodeResult* r) override {
    r->coverage_start = own_.coverage_start;
    r->key_frame_names = own_.key_frame_names;
    r->key_frames = own_.key_frames;
    r->key_frame_names.push_back("end (" + end_reason_ + ")");
    r->key_frames.push_back(state.positions());
    r->max_lag_s = NsToSeconds(max_lag_ns_seen_);
  }

 private:
  StatusOr<PilotTurn> LiveTurn(const ClothState& state, PilotTurn turn) {
    const std::vector<SessionCommand>& commands = recorder_->commands();
    if (k_ > settle_substeps_ &&
        std::count(commands.begin(), commands.end(), SessionCommand::kSaveAndNext) > 0) {
      return End("gesture", std::move(turn));
    }
    if (k_ >= max_substeps_) return End("max_seconds", std::move(turn));
    // The hands as of the clock time this state stands for (behind the clock after a hitch).
    const int64_t now = clock_->NowNs();
    const int64_t paced = recorder_->PacedClockNs(state.time_ns()).value_or(now);
    max_lag_ns_seen_ = std::max(max_lag_ns_seen_, now - paced);
    const int64_t as_of = std::max(std::min(now, paced), now - max_lag_ns_);
    source_->Poll(as_of);
    RecordNotices();  // also what the last Poll saw before the source went quiet
    if (as_of - source_->last_data_ns() > quiet_ns_) return End("source_quiet", std::move(turn));
    recorder_->SetHeadset(source_->headset());
    turn.hands = source_->hands();
    ++k_;
    return turn;
  }

  PilotTurn End(const char* reason, PilotTurn turn) {
    end_reason_ = reason;
    turn.phases.push_back("done");
    turn.end = true;
    return turn;
  }

  // Devices lost or back (an unplug mid-episode is an event, not a crash), stamped when the
  // source saw them: the live recorder's times are the same clock's (one lost while waiting for
  // the pilot is stamped before the episode's start).
  void RecordNotices() {
    for (const DeviceNotice& n : source_->TakeDeviceNotices()) {
      if (n.gap_ns > 0) {
        // A gap that began before the episode (a pause between episodes) is not this one's.
        if (n.time_ns - n.gap_ns < episode_start_ns_) continue;
        recorder_->DeviceGap(n.device, n.gap_ns, n.detail, n.time_ns);
        continue;
      }
      recorder_->DeviceEvent(n.lost ? "device_lost" : "device_reconnected", n.device, n.detail,
                             n.time_ns);
    }
  }

  const Task task_;
  const SimModel& model_;
  HandSource* source_;
  Clock* clock_;
  EpisodeRecorder* recorder_;
  const int64_t settle_substeps_, max_substeps_, quiet_ns_, max_lag_ns_;
  int64_t k_ = 0;  // substeps driven so far
  bool started_ = false;
  int64_t episode_start_ns_ = 0;
  int64_t max_lag_ns_seen_ = 0;
  std::string end_reason_ = "max_seconds";
  EpisodeResult own_;
};

}  // namespace

StatusOr<EpisodeResult> RunLiveEpisode(const VolunteerOptions& vo, const LiveEpisodeOptions& o,
                                       HandSource* source, Clock* clock,
                                       EpisodeRecorder* recorder) {
  VRG_RETURN_IF_ERROR(vo.Check());
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<EpisodeStart> start, StartEpisode(vo));
  VRG_RETURN_IF_ERROR(WaitForHands(o, source, clock));
  const int64_t wall_start_ns = MonotonicNowNs();
  LivePilot pilot(vo.task, o, start->model, source, clock, recorder);
  EpisodeResult r;
  r.task = vo.task;
  r.vertices = static_cast<int64_t>(start->model.rest.size());
  EpisodeLoopOptions loop;
  loop.intersection_check_s = 0;  // a count takes milliseconds: not on the VR loop
  return RunEpisodeLoop(start->model, start->state.get(), &pilot, recorder, wall_start_ns,
                        std::move(r), loop);
}

}  // namespace vrg
