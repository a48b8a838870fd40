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

StatusOr<EpisodeResult> RunLiveEpisode(const VolunteerOptions& vo, const LiveEpisodeOptions& o,
                                       HandSource* source, Clock* clock,
                                       EpisodeRecorder* recorder) {
  VRG_RETURN_IF_ERROR(vo.Check());
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<EpisodeStart> start, StartEpisode(vo));
  const SimModel& model = start->model;
  std::unique_ptr<ClothState>& state = start->state;

  // Wait for the pilot's hands: data from within the last quiet_end_s (a stream that is still
  // flowing, e.g. into the next episode of a session), or newer.
  const int64_t quiet_ns = static_cast<int64_t>(o.quiet_end_s * 1e9);
  const int64_t waiting_since = clock->NowNs();
  const int64_t wait_until = waiting_since + static_cast<int64_t>(o.wait_for_data_s * 1e9);
  // A pilot who just signed "save and next" for the previous episode may still hold it: this
  // episode starts once the hands leave that gesture, so it is not saved at once too.
  auto showing_save = [&] {
    const std::array<HandInput, 2>& h = source->hands();
    return CommandForGestures(ClassifyGesture(h[0], o.gestures),
                              ClassifyGesture(h[1], o.gestures)) == SessionCommand::kSaveAndNext;
  };
  for (;;) {
    source->Poll(clock->NowNs());
    if (source->last_data_ns() >= 0 && source->last_data_ns() >= waiting_since - quiet_ns &&
        !showing_save()) {
      break;
    }
    if (clock->NowNs() > wait_until) {
      return Status::IoError(source->description() + ": no hand data (other than the save " +
                             "gesture) within " + FormatNumber(o.wait_for_data_s) + " s");
    }
    clock->SleepUntilNs(clock->NowNs() + 2'000'000);
  }

  const int64_t wall_start_ns = MonotonicNowNs();
  EpisodeResult r;
  r.task = vo.task;
  r.vertices = static_cast<int64_t>(model.rest.size());
  VRG_RETURN_IF_ERROR(recorder->Begin(model, *state));
  recorder->Phase(vo.task == Task::kFlattening ? "drop" : "settle", state->time_ns());
  const double settle_s = vo.task == Task::kFlattening ? 1.5 : 0.3;
  const int64_t settle_substeps = std::llround(settle_s / model.options.substep_s);
  const int64_t max_substeps = std::llround(o.max_seconds / model.options.substep_s);
  const std::array<HandInput, 2> none{};
  auto drain = [&] {
    for (const SimEvent& e : state->events()) r.events.push_back(e);
    state->ClearEvents();
  };
  // Devices lost or back (an unplug mid-episode is an event, not a crash), stamped when the source
  // saw them: the live recorder's times are the same clock's (one lost while waiting for the pilot
  // is stamped before the episode's start).
  const int64_t episode_start_ns = clock->NowNs();
  auto record_notices = [&] {
    for (const DeviceNotice& n : source->TakeDeviceNotices()) {
      if (n.gap_ns > 0) {
        // A gap that began before the episode (a pause between episodes) is not this one's.
        if (n.time_ns - n.gap_ns < episode_start_ns) continue;
        recorder->DeviceGap(n.device, n.gap_ns, n.detail, n.time_ns);
        continue;
      }
      recorder->DeviceEvent(n.lost ? "device_lost" : "device_reconnected", n.device, n.detail,
                            n.time_ns);
    }
  };
  for (int64_t k = 0; k < settle_substeps; ++k) {
    source->Poll(clock->NowNs());  // keep the ring drained; the hands wait for the garment
    record_notices();
    VRG_RETURN_IF_ERROR(recorder->Substep(model, none, state.get()));
    drain();
  }
  r.coverage_start = Coverage(model, state->positions());
  r.key_frame_names.push_back("start");
  r.key_frames.push_back(state->positions());
  recorder->Phase("live", state->time_ns());
  std::string end_reason = "max_seconds";
  const int64_t max_lag_ns = static_cast<int64_t>(o.max_input_lag_s * 1e9);
  int64_t max_lag_ns_seen = 0;
  for (int64_t k = settle_substeps; k < max_substeps; ++k) {
    // The hands as of the clock time this state stands for (behind the clock after a hitch).
    const int64_t now = clock->NowNs();
    const int64_t paced = recorder->PacedClockNs(state->time_ns()).value_or(now);
    max_lag_ns_seen = std::max(max_lag_ns_seen, now - paced);
    const int64_t as_of = std::max(std::min(now, paced), now - max_lag_ns);
    source->Poll(as_of);
    record_notices();  // also what the last Poll saw before the source went quiet
    if (as_of - source->last_data_ns() > quiet_ns) {
      end_reason = "source_quiet";
      break;
    }
    recorder->SetHeadset(source->headset());
    VRG_RETURN_IF_ERROR(recorder->Substep(model, source->hands(), state.get()));
    drain();
    if (std::count(recorder->commands().begin(), recorder->commands().end(),
                   SessionCommand::kSaveAndNext) > 0) {
      end_reason = "gesture";
      break;
    }
  }
  r.sim_s = NsToSeconds(state->time_ns());
  r.max_lag_s = NsToSeconds(max_lag_ns_seen);
  r.key_frame_names.push_back("end (" + end_reason + ")");
  r.key_frames.push_back(state->positions());
  recorder->Phase("done", state->time_ns());
  EpisodeResult result = FinishEpisode(model, *state, wall_start_ns, &r);
  VRG_RETURN_IF_ERROR(recorder->End(model, *state, result));
  return result;
}

}  // namespace vrg
