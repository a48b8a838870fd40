// Episodes driven by live hands (a person through the pose bridge or devices) instead of the
// scripted volunteer: the same garment, start placement, simulator and recorder, stepped in real
// time with whatever hands the source reports at each substep.
//
// The episode waits for the source's first hand data (so that a sender started a little later
// lines up with simulated time 0) that is not the save gesture still held from the previous
// episode, then runs until the pilot signs "save and next" (a fist held,
// recorder/gestures.h), the source has been quiet for `quiet_end_s`, or `max_seconds` pass.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>

#include "core/hand_pose.h"
#include "core/time.h"
#include "devices/bridge_receiver.h"
#include "recorder/episode_recorder.h"
#include "recorder/gestures.h"
#include "sim/volunteer.h"

namespace vrg {

// Where live hands come from. Poll() is called once per substep on the VR loop and must not block.
class HandSource {
 public:
  virtual ~HandSource() = default;
  // Takes in whatever arrived up to `now_ns` (the clock's monotonic time).
  virtual void Poll(int64_t now_ns) = 0;
  // The newest hands (inactive when unknown or stale).
  virtual const std::array<HandInput, 2>& hands() const = 0;
  // Monotonic time of the newest hand data, or -1 before any.
  virtual int64_t last_data_ns() const = 0;
  // E.g. "bridge:udp://127.0.0.1:7788", stored in the header's input.devices.
  virtual std::string description() const = 0;
  // The newest headset pose (invalid when unknown or stale).
  virtual HeadsetPose headset() const { return {}; }
};

// Hands from pose-bridge hand messages (schemas/BRIDGE.md), and the headset from pose messages of
// a stream announced as the headset (stream_info). A hand or headset whose newest message is older
// than `stale_s` is reported inactive / invalid (so a grasp is released when a hand is lost).
class BridgeHandSource : public HandSource {
 public:
  static StatusOr<std::unique_ptr<BridgeHandSource>> Start(const std::string& udp_address,
                                                           double stale_s = 0.25);
  void Poll(int64_t now_ns) override;
  const std::array<HandInput, 2>& hands() const override { return hands_; }
  int64_t last_data_ns() const override { return last_data_ns_; }
  std::string description() const override { return "bridge:" + address_; }
  HeadsetPose headset() const override { return headset_; }
  BridgeStats stats() const { return receiver_->stats(); }
  uint16_t port() const { return receiver_->port(); }

 private:
  std::unique_ptr<BridgeReceiver> receiver_;
  std::string address_;
  int64_t stale_ns_ = 0;
  std::array<HandInput, 2> hands_{};
  std::array<int64_t, 2> hand_ns_{-1, -1};
  std::map<uint16_t, BridgeRole> roles_;  // from stream_info
  HeadsetPose headset_;
  int64_t headset_ns_ = -1;
  int64_t last_data_ns_ = -1;
};

struct LiveEpisodeOptions {
  double wait_for_data_s = 60;  // fail if the source sends no hands for this long at the start
  double quiet_end_s = 1.0;     // end when no hand data arrived for this long
  double max_seconds = 600;     // end after this much simulated (= real) time
  GestureOptions gestures;      // as the recorder's (the save gesture must be lowered to start)
  Status Check() const;
};

// Runs one live episode of `vo.task` on `vo`'s garment: waits for data, settles the garment as the
// volunteer does (0.3 s flat, 1.5 s dropped), then steps with the source's hands. `recorder`
// (real_time with `clock`) paces and logs, and its gestures end the episode; it gets the metrics
// (no fold pairs: a person's folds follow no planned rule); the headset comes from the source too.
StatusOr<EpisodeResult> RunLiveEpisode(const VolunteerOptions& vo, const LiveEpisodeOptions& o,
                                       HandSource* source, Clock* clock, EpisodeRecorder* recorder);

}  // namespace vrg
