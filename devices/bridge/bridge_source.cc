#include "devices/bridge/bridge_source.h"

#include <algorithm>
#include <cmath>

namespace vrg {

void BridgePilotState::Push(const BridgeSample& sample) {
  const BridgePacket& p = sample.packet;
  BridgeClockMap& clock = clocks_[p.stream];
  clock.Observe(p.sender_time_ns, sample.host_time_ns);
  pending_.push_back({clock.ToHost(p.sender_time_ns), p});
}

void BridgePilotState::Advance(int64_t as_of_ns) {
  while (pending_head_ < pending_.size() && pending_[pending_head_].stamp_ns <= as_of_ns) {
    const Stamped& s = pending_[pending_head_++];
    Apply(s.packet, s.stamp_ns);
  }
  if (headset_.valid && headset_stream_ >= 0) {
    Rigid3d pose;
    if (PoseAt(static_cast<uint16_t>(headset_stream_), as_of_ns, &pose) != PoseQuery::kUnknown) {
      headset_.world_from_head = pose;
    }
  }
  if (pending_head_ == pending_.size()) {
    pending_.clear();
    pending_head_ = 0;
  } else if (pending_head_ >= 1024) {
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<ptrdiff_t>(pending_head_));
    pending_head_ = 0;
  }
  Expire(as_of_ns);
}

void BridgePilotState::Apply(const BridgePacket& p, int64_t stamp_ns) {
  if (p.type == BridgeMessage::kStreamInfo) {
    roles_[p.stream] = p.info.role;
    names_[p.stream] = p.info.name;
    return;
  }
  if (p.type == BridgeMessage::kPose || p.type == BridgeMessage::kHand ||
      p.type == BridgeMessage::kGlove) {
    NoteData(p.stream, stamp_ns);
  }
  if (p.type == BridgeMessage::kPose) {
    const uint32_t need = kBridgePositionValid | kBridgeOrientationValid;
    if ((p.pose.flags & need) != need) return;
    PoseSample sample;
    sample.time_ns = stamp_ns;
    sample.world_from_device = p.pose.world_from_device;
    sample.velocity_valid = (p.pose.flags & kBridgeVelocityValid) != 0;
    sample.linear_velocity_mps = p.pose.linear_velocity_mps;
    sample.angular_velocity_radps = p.pose.angular_velocity_radps;
    poses_.try_emplace(p.stream, 64, 50'000'000).first->second.Push(sample);
    const auto role = roles_.find(p.stream);
    if (role == roles_.end()) return;
    if (role->second == BridgeRole::kHeadset) {
      headset_.valid = true;
      headset_.world_from_head = p.pose.world_from_device;
      headset_ns_ = stamp_ns;
      headset_stream_ = p.stream;
    } else if (role->second == BridgeRole::kLeftWrist || role->second == BridgeRole::kRightWrist) {
      const int h = role->second == BridgeRole::kLeftWrist ? 0 : 1;
      wrist_[h] = p.pose.world_from_device;
      wrist_ns_[h] = stamp_ns;
      ComposeGloveHand(h, stamp_ns);
    }
    return;
  }
  if (p.type == BridgeMessage::kGlove) {
    const int h = static_cast<int>(p.glove.side);
    glove_[h] = p.glove;
    glove_ns_[h] = stamp_ns;
    ComposeGloveHand(h, stamp_ns);
    return;
  }
  if (p.type != BridgeMessage::kHand) return;
  const int h = static_cast<int>(p.hand_side);
  hands_[h] = p.hand;
  hands_[h].time_ns = stamp_ns;
  hand_ns_[h] = stamp_ns;
  last_data_ns_ = std::max(last_data_ns_, stamp_ns);
}

void BridgePilotState::NoteData(uint16_t stream, int64_t stamp_ns) {
  auto [it, first] = data_ns_.try_emplace(stream, stamp_ns);
  if (first) return;
  if (stamp_ns - it->second > kGapNs) {
    const auto name = names_.find(stream);
    const auto role = roles_.find(stream);
    const std::string device =
        "bridge:" + (name != names_.end() && !name->second.empty() ? name->second
                     : role != roles_.end()                        ? BridgeRoleName(role->second)
                                            : "stream " + std::to_string(stream));
    DeviceNotice n;
    n.lost = false;
    n.device = device;
    n.detail = "no data";
    n.time_ns = stamp_ns;
    n.gap_ns = stamp_ns - it->second;
    gaps_.push_back(n);
  }
  it->second = std::max(it->second, stamp_ns);
}

std::vector<BridgePilotState::PoseStream> BridgePilotState::pose_streams() const {
  std::vector<PoseStream> out;
  for (const auto& [stream, history] : poses_) {
    PoseStream s;
    s.stream = stream;
    if (const auto r = roles_.find(stream); r != roles_.end()) s.role = r->second;
    if (const auto n = names_.find(stream); n != names_.end()) s.name = n->second;
    s.newest_ns = history.newest_ns();
    out.push_back(s);
  }
  return out;
}

PoseQuery BridgePilotState::PoseAt(uint16_t stream, int64_t time_ns,
                                   Rigid3d* world_from_device) const {
  const auto h = poses_.find(stream);
  return h == poses_.end() ? PoseQuery::kUnknown : h->second.Query(time_ns, world_from_device);
}

void BridgePilotState::ComposeGloveHand(int h, int64_t stamp_ns) {
  if (glove_ns_[h] < 0 || wrist_ns_[h] < 0) return;
  if (stamp_ns - glove_ns_[h] > stale_ns_ || stamp_ns - wrist_ns_[h] > stale_ns_) return;
  hands_[h] = HandFromGlove(glove_[h], wrist_[h], glove_ns_[h], glove_skeleton_);
  hand_ns_[h] = std::min(glove_ns_[h], wrist_ns_[h]);  // stale when either is
  last_data_ns_ = std::max(last_data_ns_, stamp_ns);
}

void BridgePilotState::Expire(int64_t as_of_ns) {
  for (int h = 0; h < 2; ++h) {
    if (hand_ns_[h] >= 0 && as_of_ns - hand_ns_[h] > stale_ns_) hands_[h].active = false;
  }
  if (headset_ns_ >= 0 && as_of_ns - headset_ns_ > stale_ns_) headset_.valid = false;
}

StatusOr<std::unique_ptr<BridgeHandSource>> BridgeHandSource::Start(const std::string& address,
                                                                    double stale_s,
                                                                    RawLogWriter* raw_log,
                                                                    double glove_scale) {
  BridgeReceiverOptions o;
  VRG_RETURN_IF_ERROR(ParseUdpAddress(address, &o.host, &o.port));
  o.raw_log = raw_log;
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<BridgeReceiver> receiver, BridgeReceiver::Start(o));
  std::unique_ptr<BridgeHandSource> s(new BridgeHandSource(static_cast<int64_t>(stale_s * 1e9),
                                                           GloveSkeleton().Scaled(glove_scale)));
  s->receiver_ = std::move(receiver);
  s->address_ = "udp://" + o.host + ":" + std::to_string(s->receiver_->port());
  return s;
}

nlohmann::json BridgeHandSource::StatsJson() const {
  return {{"bridge", stats().ToJson()}};
}

void BridgeHandSource::Poll(int64_t as_of_ns) {
  BridgeSample sample;
  while (receiver_->Pop(&sample)) pilot_.Push(sample);
  pilot_.Advance(as_of_ns);
}

}  // namespace vrg
