// Episodes driven by live hands (a person through the pose bridge or devices) instead of the
// scripted volunteer: the same garment, start placement, simulator and recorder, stepped in real
// time with whatever hands the source reports at each substep.
//
// The episode waits for the source's first hand data (so that a sender started a little later
// lines up with simulated time 0) that is not the save gesture still held from the previous
// episode, then runs until the pilot signs "save and next" (a fist held,
// recorder/gestures.h), the source has been quiet for `quiet_end_s`, or `max_seconds` pass.
#pragma once

#include "core/time.h"
#include "devices/hand_source.h"
#include "recorder/episode_recorder.h"
#include "recorder/gestures.h"
#include "sim/episodes/volunteer.h"

namespace vrg {

struct LiveEpisodeOptions {
  double wait_for_data_s = 60;  // fail if the source sends no hands for this long at the start
  double quiet_end_s = 1.0;     // end when no hand data arrived for this long
  double max_seconds = 600;     // end after this much simulated (= real) time
  // A simulator that fell behind the clock (a hitch on the VR loop) takes the hands as they were at
  // its own time, so they do not jump ahead of the cloth; at most this far behind the clock (then
  // they skip ahead rather than lag further). >= 0; 0: always the newest hands.
  double max_input_lag_s = 0.5;
  GestureOptions gestures;  // as the recorder's (the save gesture must be lowered to start)
  Status Check() const;
};

// Runs one live episode of `vo.task` on `vo`'s garment: waits for data, settles the garment as the
// volunteer does (0.3 s flat, 1.5 s dropped), then steps with the source's hands. `recorder`
// (real_time with `clock`) paces and logs, and its gestures end the episode; it gets the metrics
// (no fold pairs: a person's folds follow no planned rule); the headset comes from the source too.
StatusOr<EpisodeResult> RunLiveEpisode(const VolunteerOptions& vo, const LiveEpisodeOptions& o,
                                       HandSource* source, Clock* clock, EpisodeRecorder* recorder);

}  // namespace vrg
