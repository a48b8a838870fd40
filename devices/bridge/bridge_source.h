// The pilot through the pose bridge (schemas/BRIDGE.md): the state its messages describe, and the
// live source on a UDP receiver.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/hand_pose.h"
#include "devices/bridge/bridge_receiver.h"
#include "devices/bridge/glove.h"
#include "devices/hand_source.h"
#include "devices/pose_history.h"
#include "devices/replay/raw_log.h"

namespace vrg {

// What the bridge's messages say about the pilot: hands from hand messages (schemas/BRIDGE.md),
// the headset from pose messages of a stream announced as the headset (stream_info). A hand or
// headset whose newest message is older than `stale_ns` is inactive / invalid (so a grasp is
// released when a hand is lost). A hand's time_ns is its sender time mapped onto the host clock
// (BridgeClockMap), not its arrival time; the same stamp orders messages into the state: Push()
// queues what arrived, Advance(t) takes in what was taken by t. Shared by the live and the
// replayed bridge sources.
class BridgePilotState {
 public:
  // `glove`: the skeleton gloves are composed with (devices/bridge/glove.h).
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

}  // namespace vrg
