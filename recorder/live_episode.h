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
#include <atomic>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/hand_pose.h"
#include "core/time.h"
#include "devices/bridge_receiver.h"
#include "devices/hotplug.h"
#include "devices/orientation_filter.h"
#include "devices/pose_history.h"
#include "devices/raw_hid_logger.h"
#include "devices/raw_log.h"
#include "devices/vive_device.h"
#include "recorder/episode_recorder.h"
#include "recorder/gestures.h"
#include "sim/volunteer.h"

namespace vrg {

struct DeviceNotice {
  bool lost = true;     // false: reconnected (or a gap)
  std::string device;   // e.g. "vive:LHR-D8EC5307"
  std::string detail;   // why it was lost; what caused a gap
  int64_t time_ns = 0;  // the source's clock (Poll's time) when it saw the change
  // > 0: not a loss but a gap of this long in the device's data (the recording's device_gap):
  // reports dropped by a full ring, samples the device numbered but never sent, a stalled stream.
  int64_t gap_ns = 0;
};

// Where live hands come from. Poll() is called once per substep on the VR loop and must not block.
class HandSource {
 public:
  virtual ~HandSource() = default;
  // Takes in whatever has arrived and was taken (sender time on the host clock) at or before
  // `as_of_ns` (monotonic): the live loop passes the clock time the simulator's state stands for,
  // so a simulator running behind the clock sees the hands as they were at its own time. Data
  // taken later waits for a later call.
  virtual void Poll(int64_t as_of_ns) = 0;
  // The newest hands (inactive when unknown or stale).
  virtual const std::array<HandInput, 2>& hands() const = 0;
  // Monotonic time of the newest hand data, or -1 before any.
  virtual int64_t last_data_ns() const = 0;
  // E.g. "bridge:udp://127.0.0.1:7788", stored in the header's input.devices.
  virtual std::string description() const = 0;
  // The newest headset pose (invalid when unknown or stale).
  virtual HeadsetPose headset() const { return {}; }
  // Devices that went away or came back, and gaps in their data, since the last call, for the
  // recording's events.
  virtual std::vector<DeviceNotice> TakeDeviceNotices() { return {}; }
  // What the source counted (datagrams, loss, garbage, ring overflow...), for the session log;
  // null when it counts nothing.
  virtual nlohmann::json StatsJson() const { return nullptr; }
};

// What the bridge's messages say about the pilot: hands from hand messages (schemas/BRIDGE.md),
// the headset from pose messages of a stream announced as the headset (stream_info). A hand or
// headset whose newest message is older than `stale_ns` is inactive / invalid (so a grasp is
// released when a hand is lost). A hand's time_ns is its sender time mapped onto the host clock
// (BridgeClockMap), not its arrival time; the same stamp orders messages into the state: Push()
// queues what arrived, Advance(t) takes in what was taken by t. Shared by the live and the
// replayed bridge sources.
class BridgePilotState {
 public:
  // `glove`: the skeleton gloves are composed with (devices/glove.h).
  explicit BridgePilotState(int64_t stale_ns, const GloveSkeleton& glove = {})
      : stale_ns_(stale_ns), glove_skeleton_(glove) {
    pending_.reserve(4096);
  }
  // A message that arrived (host_time_ns: its arrival): stamped with its sender time on the host
  // clock (per stream; never later than its arrival) and queued.
  void Push(const BridgeSample& sample);
  // Takes in the queued messages stamped at or before `as_of_ns`, in arrival order (a later one
  // holds back those behind it), then marks hands and headset stale as of then.
  void Advance(int64_t as_of_ns);
  size_t pending() const { return pending_.size() - pending_head_; }
  const std::array<HandInput, 2>& hands() const { return hands_; }
  int64_t last_data_ns() const { return last_data_ns_; }  // newest stamp taken in
  // The headset as of the last Advance() time: its pose stream's history there (the newest sample
  // predicted forward, up to 50 ms); invalid when stale or never announced.
  const HeadsetPose& headset() const { return headset_; }

  // Tracker poses: every pose stream taken in so far (headset, wrist trackers, other trackers),
  // with its announced role (kTracker until announced) and name, and "where was it at time t"
  // from its recent samples (devices/pose_history.h: exact, interpolated, or predicted up to
  // 50 ms past the newest; unknown otherwise).
  struct PoseStream {
    uint16_t stream = 0;
    BridgeRole role = BridgeRole::kTracker;
    std::string name;
    int64_t newest_ns = -1;  // stamp of its newest sample
  };
  std::vector<PoseStream> pose_streams() const;
  PoseQuery PoseAt(uint16_t stream, int64_t time_ns, Rigid3d* world_from_device) const;
  // Gaps since the last call: a stream whose consecutive data messages (pose, hand, glove) are
  // stamped more than `kGapNs` apart (a stalled sender, loss, a full receiver ring), as notices
  // for "bridge:NAME" (the announced name, else the role), at the later message's stamp.
  static constexpr int64_t kGapNs = 100'000'000;
  std::vector<DeviceNotice> TakeGaps() { return std::exchange(gaps_, {}); }

 private:
  struct Stamped {
    int64_t stamp_ns;
    BridgePacket packet;
  };
  void Apply(const BridgePacket& p, int64_t stamp_ns);
  void Expire(int64_t as_of_ns);
  int64_t stale_ns_;
  std::vector<Stamped> pending_;  // arrived, not yet taken in: [pending_head_, end)
  size_t pending_head_ = 0;
  std::array<HandInput, 2> hands_{};
  std::array<int64_t, 2> hand_ns_{-1, -1};
  std::map<uint16_t, BridgeRole> roles_;   // from stream_info
  std::map<uint16_t, std::string> names_;  // from stream_info
  std::map<uint16_t, PoseHistory> poses_;  // per pose stream: recent samples
  std::map<uint16_t, int64_t> data_ns_;    // per stream: its newest data message's stamp
  std::vector<DeviceNotice> gaps_;
  void NoteData(uint16_t stream, int64_t stamp_ns);
  std::map<uint16_t, BridgeClockMap> clocks_;  // per stream: sender -> host clock
  HeadsetPose headset_;
  int64_t headset_ns_ = -1;
  int headset_stream_ = -1;
  int64_t last_data_ns_ = -1;
  // Gloves: the latest glove and wrist-tracker pose per side, composed into the hand whenever
  // either arrives while the other is fresh.
  void ComposeGloveHand(int side, int64_t host_ns);
  GloveSkeleton glove_skeleton_;
  std::array<GloveState, 2> glove_{};
  std::array<int64_t, 2> glove_ns_{-1, -1};
  std::array<Rigid3d, 2> wrist_{};
  std::array<int64_t, 2> wrist_ns_{-1, -1};
};

// The pilot through a live pose-bridge receiver. With `raw_log` set (it must outlive the source)
// every datagram is also appended to it as it arrived, for replay (RawLogHandSource).
class BridgeHandSource : public HandSource {
 public:
  // `glove_scale`: the wearer's hand size against the default glove skeleton.
  static StatusOr<std::unique_ptr<BridgeHandSource>> Start(const std::string& udp_address,
                                                           double stale_s = 0.25,
                                                           RawLogWriter* raw_log = nullptr,
                                                           double glove_scale = 1.0);
  void Poll(int64_t as_of_ns) override;
  const std::array<HandInput, 2>& hands() const override { return pilot_.hands(); }
  int64_t last_data_ns() const override { return pilot_.last_data_ns(); }
  std::string description() const override { return "bridge:" + address_; }
  HeadsetPose headset() const override { return pilot_.headset(); }
  BridgeStats stats() const { return receiver_->stats(); }
  std::vector<DeviceNotice> TakeDeviceNotices() override { return pilot_.TakeGaps(); }
  nlohmann::json StatsJson() const override;
  uint16_t port() const { return receiver_->port(); }

 private:
  BridgeHandSource(int64_t stale_ns, const GloveSkeleton& glove) : pilot_(stale_ns, glove) {}
  std::unique_ptr<BridgeReceiver> receiver_;
  std::string address_;
  BridgePilotState pilot_;
};

// The pilot replayed from a raw log (devices/raw_log.h) that a live session wrote: its bridge
// datagrams go through the same filter and pilot state as live ones, each when the clock has
// advanced as far past the first Poll() as the datagram arrived after the log's first record. On a
// FakeClock (record --input replay:FILE) a replay runs as fast as the simulator allows and is
// deterministic: two replays of one log give bit-identical recordings.
class RawLogHandSource : public HandSource {
 public:
  // Gloves are composed with the skeleton scale the log's header names (1 when it has none).
  static StatusOr<std::unique_ptr<RawLogHandSource>> Open(const std::string& path,
                                                          double stale_s = 0.25);
  void Poll(int64_t as_of_ns) override;
  const std::array<HandInput, 2>& hands() const override { return pilot_.hands(); }
  int64_t last_data_ns() const override { return pilot_.last_data_ns(); }
  std::string description() const override { return "replay:" + path_; }
  HeadsetPose headset() const override { return pilot_.headset(); }
  const BridgeStats& stats() const { return filter_.stats(); }
  std::vector<DeviceNotice> TakeDeviceNotices() override { return pilot_.TakeGaps(); }
  nlohmann::json StatsJson() const override;
  // The log's host time the last Poll() reached (the first datagram's at the first Poll, then
  // as far on as the clock has advanced); INT64_MIN before any Poll. Paces the log's other
  // devices (RawLogHidBackend::SetGate) on the same time line.
  int64_t log_time_ns() const { return log_time_ns_; }
  // Datagrams not yet delivered; the log's own damage, if any ("" when it was read whole).
  size_t remaining() const { return datagrams_.size() - next_; }
  const std::string& truncated() const { return truncated_; }

 private:
  RawLogHandSource(int64_t stale_ns, const GloveSkeleton& glove) : pilot_(stale_ns, glove) {}
  std::string path_;
  std::vector<RawRecord> datagrams_;  // the log's kBridgeDatagram records, in file order
  std::string truncated_;
  size_t next_ = 0;
  int64_t anchor_ns_ = -1;  // clock time of the first Poll
  int64_t log_time_ns_ = std::numeric_limits<int64_t>::min();
  BridgeDatagramFilter filter_;
  BridgePilotState pilot_;
};

// Reopens a Vive headset that came back: its IMU by product and serial (a replug may give it a new
// path) and, with `lightcap` set and `io.raw_log` given, a lightcap logger that was lost, on the
// same device's interface 1, into *lightcap (logging on `lightcap_stream` again). NotFound while
// the headset is not back. Meant for ImuHeadsetSource's reopen thread: the caller must not touch
// *lightcap until that thread is joined (destroying the source joins it).
StatusOr<std::unique_ptr<ViveImuDevice>> ReopenViveHeadset(
    HidBackend* backend, const HidDeviceInfo& imu, const ViveImuDeviceOptions& io,
    std::unique_ptr<RawHidLogger>* lightcap = nullptr, uint16_t lightcap_stream = 2);

// The headset's orientation from a Vive-family IMU (3-DoF: devices/vive_device.h, the per-model
// axis fix-ups and devices/orientation_filter.h) with the hands from `inner` (the pose bridge). The
// position is fixed at `eye_m` (no lighthouse solving); yaw has no reference, so the first
// orientation is turned about +y to look along `forward` (the table). A valid 6-DoF headset from
// `inner` (a bridge stream announced as the headset) wins. When the IMU is lost (unplugged) the
// headset falls back to `inner`'s and a notice says so once. With `reopen`, a lost IMU is reopened
// on a background thread (never on the VR loop: the init sequence reads feature reports) when
// `hotplug` reports a Valve device arriving, or every `retry_s` without one; the filter then starts
// over (a new device clock) and a notice says it is back.
class ImuHeadsetSource : public HandSource {
 public:
  using Reopen = std::function<StatusOr<std::unique_ptr<ViveImuDevice>>()>;
  ImuHeadsetSource(std::unique_ptr<HandSource> inner, std::unique_ptr<ViveImuDevice> imu,
                   uint16_t product_id, const Vec3d& eye_m, const Vec3d& forward,
                   Reopen reopen = nullptr, HotplugMonitor* hotplug = nullptr,
                   double retry_s = 2.0);
  ~ImuHeadsetSource() override;
  void Poll(int64_t now_ns) override;
  const std::array<HandInput, 2>& hands() const override { return inner_->hands(); }
  int64_t last_data_ns() const override { return inner_->last_data_ns(); }
  std::string description() const override;
  HeadsetPose headset() const override;
  // Also a gap notice when consecutive IMU samples are more than `kImuGapNs` apart on the
  // device's clock (dropped reports, lost samples).
  std::vector<DeviceNotice> TakeDeviceNotices() override;
  nlohmann::json StatsJson() const override;
  static constexpr int64_t kImuGapNs = 10'000'000;
  int64_t imu_samples() const { return samples_; }
  int reconnects() const { return reconnects_; }
  const ImuAxisSigns& axes() const { return axes_; }

 private:
  void StartReopen();
  std::unique_ptr<HandSource> inner_;
  std::unique_ptr<ViveImuDevice> imu_;
  ImuAxisSigns axes_;
  std::string name_;  // "vive:SERIAL", fixed at the first open
  Vec3d eye_m_, forward_;
  OrientationFilter filter_;
  std::vector<ViveImuReading> readings_;
  bool aligned_ = false;
  Quatd world_from_filter_;  // the yaw alignment
  int64_t samples_ = 0;
  int64_t last_device_ns_ = -1;  // newest sample's device time (-1: none, or a new device)
  uint64_t last_overflow_ = 0;   // the device's ring_overflow at the last Poll
  int64_t gaps_ = 0, lost_samples_before_ = 0, overflow_before_ = 0;  // over reopened devices
  bool lost_reported_ = false;
  std::vector<DeviceNotice> notices_;
  // Reconnection.
  Reopen reopen_;
  HotplugMonitor* hotplug_;
  int64_t retry_ns_;
  int64_t next_retry_ns_ = -1;
  std::vector<HotplugEvent> hotplug_events_;
  std::thread reopen_thread_;
  std::atomic<bool> reopen_done_{false};
  StatusOr<std::unique_ptr<ViveImuDevice>> reopened_{nullptr};
  int reconnects_ = 0;
};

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
