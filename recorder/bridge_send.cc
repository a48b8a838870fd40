#include "recorder/bridge_send.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "core/time.h"
#include "devices/bridge/bridge_protocol.h"
#include "devices/bridge/bridge_receiver.h"
#include "devices/bridge/glove.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

// The reference sender's streams: the headset and both hands of a recording (26-joint hands, or
// with gloves gloves on streams 1 and 2 and their wrist trackers on 3 and 4).
constexpr uint16_t kHeadsetStream = 0, kLeftStream = 1, kRightStream = 2, kLeftWristStream = 3,
                   kRightWristStream = 4;

Status SendStreamInfo(BridgeSender* s, int64_t now_ns, bool gloves) {
  std::vector<std::pair<uint16_t, BridgeStreamInfo>> streams = {
      {kHeadsetStream, {BridgeRole::kHeadset, "replay-headset"}},
      {kLeftStream, {BridgeRole::kLeftHand, gloves ? "replay-left-glove" : "replay-left"}},
      {kRightStream, {BridgeRole::kRightHand, gloves ? "replay-right-glove" : "replay-right"}}};
  if (gloves) {
    streams.push_back({kLeftWristStream, {BridgeRole::kLeftWrist, "replay-left-wrist"}});
    streams.push_back({kRightWristStream, {BridgeRole::kRightWrist, "replay-right-wrist"}});
  }
  for (const auto& [id, info] : streams) {
    BridgePacket p;
    p.type = BridgeMessage::kStreamInfo;
    p.stream = id;
    p.sender_time_ns = now_ns;
    p.info = info;
    VRG_RETURN_IF_ERROR(s->Send(p));
  }
  return Status::Ok();
}

// Sends one recording's records, paced at their recorded times.
class RecordingBridgeSender {
 public:
  RecordingBridgeSender(const BridgeSendOptions& a, BridgeSender* sender)
      : a_(a),
        sender_(sender),
        wall_start_(MonotonicNowNs()),
        // A recording logs the hands only when they change and the headset once a frame; a
        // tracking system streams them at its rate whether they move or not. So held hands and
        // headset go out again every 1/hand_rate_hz of wall time until the next record (else a
        // receiver would take a still hand for a lost one). Unpaced (speed 0) there is no wall
        // rate to keep: no repeats.
        repeat_ns_(a.speed > 0
                       ? std::max<int64_t>(1, static_cast<int64_t>(1e9 / a.hand_rate_hz * a.speed))
                       : 0) {}

  Status Send(const InputRecord* in, const FrameRecord* f);
  int64_t hands() const { return hands_; }
  int64_t poses() const { return poses_; }
  int64_t wall_start_ns() const { return wall_start_; }

 private:
  int64_t Pace(int64_t t);
  Status SendHands(const InputRecord& in, int64_t now, int64_t t);
  Status SendHeadset(const HeadsetPose& headset, int64_t now, int64_t t);
  Status SendRepeatsBefore(int64_t t);

  const BridgeSendOptions& a_;
  BridgeSender* sender_;
  const int64_t wall_start_, repeat_ns_;
  int64_t first_ns_ = -1, last_info_ns_ = -1, hands_ = 0, poses_ = 0;
  std::optional<InputRecord> held_;
  std::optional<HeadsetPose> held_headset_;
  int64_t held_t_ = 0, held_headset_t_ = 0;
};

// Paces a record at recording time t (ns); returns its stamp on the sender's clock: when it is due
// (the sample is "taken" then, so a sender that fell behind sends true times late), or the send
// time with speed 0.
int64_t RecordingBridgeSender::Pace(int64_t t) {
  if (first_ns_ < 0) first_ns_ = t;
  if (a_.speed > 0) {
    const int64_t due = wall_start_ + static_cast<int64_t>((t - first_ns_) / a_.speed);
    const int64_t wait = due - MonotonicNowNs();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    return due;
  }
  return MonotonicNowNs();
}

// The hands of one input record, stamped `now` (sender clock) at recording time `t`.
Status RecordingBridgeSender::SendHands(const InputRecord& in, int64_t now, int64_t t) {
  BridgePacket p;
  p.sender_time_ns = now;
  p.source_time = static_cast<uint64_t>(t);
  for (int h = 0; h < 2; ++h) {
    if (a_.gloves) {
      // A glove per hand (finger bones fitted to the recorded fingertips) and its wrist tracker.
      const HandSide side = static_cast<HandSide>(h);
      p.type = BridgeMessage::kPose;
      p.stream = h == 0 ? kLeftWristStream : kRightWristStream;
      p.pose = BridgePose{};
      p.pose.world_from_device = in.hands[h].world_from_wrist;
      p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked |
                     kBridgeOrientationTracked;
      VRG_RETURN_IF_ERROR(sender_->Send(p));
      p.type = BridgeMessage::kGlove;
      p.stream = h == 0 ? kLeftStream : kRightStream;
      p.glove = GloveFromHand(side, in.hands[h]);
    } else {
      p.type = BridgeMessage::kHand;
      p.stream = h == 0 ? kLeftStream : kRightStream;
      p.hand_side = static_cast<HandSide>(h);
      p.hand = in.hands[h];
    }
    VRG_RETURN_IF_ERROR(sender_->Send(p));
    ++hands_;
  }
  return Status::Ok();
}

// The headset pose of one frame record, stamped `now` at recording time `t`.
Status RecordingBridgeSender::SendHeadset(const HeadsetPose& headset, int64_t now, int64_t t) {
  BridgePacket p;
  p.sender_time_ns = now;
  p.source_time = static_cast<uint64_t>(t);
  p.type = BridgeMessage::kPose;
  p.stream = kHeadsetStream;
  p.pose.world_from_device = headset.world_from_head;
  p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked |
                 kBridgeOrientationTracked;
  VRG_RETURN_IF_ERROR(sender_->Send(p));
  ++poses_;
  return Status::Ok();
}

// Repeats of the held hands and headset due before recording time t, in time order across the
// two streams.
Status RecordingBridgeSender::SendRepeatsBefore(int64_t t) {
  while (repeat_ns_ > 0) {
    const int64_t hand_due = held_ ? held_t_ + repeat_ns_ : std::numeric_limits<int64_t>::max();
    const int64_t head_due =
        held_headset_ ? held_headset_t_ + repeat_ns_ : std::numeric_limits<int64_t>::max();
    const int64_t due = std::min(hand_due, head_due);
    if (due >= t) break;
    if (hand_due <= head_due) {
      held_t_ = due;
      VRG_RETURN_IF_ERROR(SendHands(*held_, Pace(due), due));
    } else {
      held_headset_t_ = due;
      VRG_RETURN_IF_ERROR(SendHeadset(*held_headset_, Pace(due), due));
    }
  }
  return Status::Ok();
}

Status RecordingBridgeSender::Send(const InputRecord* in, const FrameRecord* f) {
  const int64_t t = in ? in->time_ns : f->time_ns;
  VRG_RETURN_IF_ERROR(SendRepeatsBefore(t));
  const int64_t now = Pace(t);
  if (last_info_ns_ < 0 || now - last_info_ns_ > 1'000'000'000) {
    VRG_RETURN_IF_ERROR(SendStreamInfo(sender_, now, a_.gloves));
    last_info_ns_ = now;
  }
  if (in) {
    VRG_RETURN_IF_ERROR(SendHands(*in, now, t));
    held_ = *in;
    held_t_ = t;
  } else if (f->headset.valid && !a_.no_headset) {
    VRG_RETURN_IF_ERROR(SendHeadset(f->headset, now, t));
    held_headset_ = f->headset;
    held_headset_t_ = t;
  } else if (!f->headset.valid) {
    held_headset_.reset();  // the recorded headset was lost: so is the stream
  }
  return Status::Ok();
}

}  // namespace

nlohmann::json BridgeSendReport::ToJson() const {
  return {{"recording", recording},       {"to", to},         {"hand_packets", hand_packets},
          {"pose_packets", pose_packets}, {"wall_s", wall_s}, {"speed", speed}};
}

StatusOr<BridgeSendReport> SendRecordingOverBridge(const BridgeSendOptions& a) {
  std::string host;
  uint16_t port = 0;
  VRG_RETURN_IF_ERROR(ParseUdpAddress(a.to, &host, &port));
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordingReader> reader,
                       RecordingReader::Open(a.recording));
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<BridgeSender> sender,
                       BridgeSender::Connect(host, port));
  RecordingBridgeSender send(a, sender.get());
  VRG_RETURN_IF_ERROR(reader->ForEach(
      [&](const InputRecord* in, const FrameRecord* f) { return send.Send(in, f); }));
  BridgeSendReport report;
  report.recording = a.recording;
  report.to = host + ":" + std::to_string(port);
  report.hand_packets = send.hands();
  report.pose_packets = send.poses();
  report.wall_s = NsToSeconds(MonotonicNowNs() - send.wall_start_ns());
  report.speed = a.speed;
  return report;
}

}  // namespace vrg
