#include "devices/bridge/bridge_protocol.h"

#include <zlib.h>

#include <cmath>
#include <cstring>

#include "core/byte_cursor.h"

namespace vrg {
namespace {

constexpr uint8_t kMagic[4] = {'V', 'R', 'G', 'B'};
constexpr size_t kPoseBytes = 56;
constexpr size_t kJointBytes = 32;
constexpr size_t kHandBytes = 4 + kNumHandJoints * kJointBytes + 28;
constexpr uint8_t kOpenXr26 = 1;
constexpr uint8_t kGlove15 = 2;
constexpr size_t kGloveBytes = 4 + kGloveBones * 16 + 8;
constexpr size_t kMaxNameBytes = 64;

// The bridge's float fields: f32 on the wire, double in memory.
void PutF32(PacketWriter* w, double v) { w->Put(static_cast<float>(v)); }
void PutVec(PacketWriter* w, const Vec3d& v) {
  PutF32(w, v.x);
  PutF32(w, v.y);
  PutF32(w, v.z);
}
void PutQuat(PacketWriter* w, const Quatd& q) {  // x, y, z, w as OpenXR and most SDKs order them
  PutF32(w, q.x);
  PutF32(w, q.y);
  PutF32(w, q.z);
  PutF32(w, q.w);
}

// A finite f32; the first bad one fails the cursor with its offset and field.
double GetF32(ByteCursor* r, const char* field) {
  const uint64_t at = r->offset();
  const float v = r->F32(field);
  if (!std::isfinite(v)) r->FailField(at, field, "not a finite number");
  return v;
}
Vec3d GetVec(ByteCursor* r, const char* field) {
  Vec3d v;
  v.x = GetF32(r, field);
  v.y = GetF32(r, field);
  v.z = GetF32(r, field);
  return v;
}
Quatd GetQuat(ByteCursor* r, const char* field, bool must_be_unit) {
  const uint64_t at = r->offset();
  Quatd q;
  q.x = GetF32(r, field);
  q.y = GetF32(r, field);
  q.z = GetF32(r, field);
  q.w = GetF32(r, field);
  const double norm = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (must_be_unit && std::abs(norm - 1) > 1e-3) {
    r->FailField(at, field, "not a unit quaternion (norm " + std::to_string(norm) + ")");
  }
  return norm > 0 ? q.Normalized() : Quatd();
}

void EncodePose(const BridgePose& p, PacketWriter* w) {
  PutVec(w, p.world_from_device.translation);
  PutQuat(w, p.world_from_device.rotation);
  PutVec(w, p.linear_velocity_mps);
  PutVec(w, p.angular_velocity_radps);
  w->Put<uint32_t>(p.flags);
}

void EncodeHand(HandSide side, const HandInput& h, PacketWriter* w) {
  w->Put<uint8_t>(static_cast<uint8_t>(side));
  w->Put<uint8_t>(kOpenXr26);
  w->Put<uint8_t>(kNumHandJoints);
  w->Put<uint8_t>(h.active ? 1 : 0);
  for (const HandJointPose& j : h.joints) {
    PutVec(w, j.world_from_joint.translation);
    PutQuat(w, j.world_from_joint.rotation);
    PutF32(w, j.radius_m);
  }
  for (const HandJointPose& j : h.joints) {
    w->Put<uint8_t>((j.position_valid ? 1 : 0) | (j.orientation_valid ? 2 : 0) |
                    (j.tracked ? 4 : 0));
  }
  w->Put<uint16_t>(0);
}

void EncodeGlove(const GloveState& g, PacketWriter* w) {
  w->Put<uint8_t>(static_cast<uint8_t>(g.side));
  w->Put<uint8_t>(kGlove15);
  w->Put<uint8_t>(kGloveBones);
  w->Put<uint8_t>(g.active ? 1 : 0);
  for (const Quatd& q : g.wrist_from_bone) PutQuat(w, q);
  PutF32(w, g.battery);
  w->Put<int16_t>(g.signal);
  w->Put<uint16_t>(0);
}

}  // namespace

const char* BridgeMessageName(BridgeMessage type) {
  switch (type) {
    case BridgeMessage::kPose:
      return "pose";
    case BridgeMessage::kHand:
      return "hand";
    case BridgeMessage::kStreamInfo:
      return "stream_info";
    case BridgeMessage::kGlove:
      return "glove";
  }
  return "?";
}

const char* BridgeRoleName(BridgeRole role) {
  switch (role) {
    case BridgeRole::kHeadset:
      return "headset";
    case BridgeRole::kTracker:
      return "tracker";
    case BridgeRole::kLeftHand:
      return "left_hand";
    case BridgeRole::kRightHand:
      return "right_hand";
    case BridgeRole::kLeftWrist:
      return "left_wrist";
    case BridgeRole::kRightWrist:
      return "right_wrist";
  }
  return "?";
}

void EncodeBridgePacket(const BridgePacket& p, std::vector<uint8_t>* out) {
  const size_t start = out->size();
  PacketWriter w(out);
  for (uint8_t b : kMagic) w.Put<uint8_t>(b);
  w.Put<uint16_t>(kBridgeVersion);
  w.Put<uint16_t>(static_cast<uint16_t>(p.type));
  w.Put<uint32_t>(p.sequence);
  w.Put<uint16_t>(p.stream);
  w.Put<uint16_t>(0);  // payload length, patched below
  w.Put<int64_t>(p.sender_time_ns);
  w.Put<uint64_t>(p.source_time);
  switch (p.type) {
    case BridgeMessage::kPose:
      EncodePose(p.pose, &w);
      break;
    case BridgeMessage::kHand:
      EncodeHand(p.hand_side, p.hand, &w);
      break;
    case BridgeMessage::kGlove:
      EncodeGlove(p.glove, &w);
      break;
    case BridgeMessage::kStreamInfo: {
      const std::string name = p.info.name.substr(0, kMaxNameBytes);
      w.Put<uint8_t>(static_cast<uint8_t>(p.info.role));
      w.Put<uint8_t>(static_cast<uint8_t>(name.size()));
      out->insert(out->end(), name.begin(), name.end());
      break;
    }
  }
  const uint16_t payload = static_cast<uint16_t>(out->size() - start - kBridgeHeaderBytes);
  std::memcpy(out->data() + start + 14, &payload, 2);
  const uint32_t crc =
      static_cast<uint32_t>(crc32(0L, out->data() + start, static_cast<uInt>(out->size() - start)));
  w.Put<uint32_t>(crc);
}

namespace {

Status Fail(const std::string& what) { return Status::InvalidArgument("bridge packet: " + what); }

// The payload of a fixed-size message is exactly its size.
Status ExpectPayload(uint16_t payload, BridgeMessage type, size_t bytes) {
  if (payload == bytes) return Status::Ok();
  return Fail("byte 14 (payload_length): " + std::to_string(payload) + " for a " +
              BridgeMessageName(type) + " message, expected " + std::to_string(bytes));
}

// The payloads, read by `r` from byte 32 of the datagram at `data`.
Status ParsePose(const uint8_t* data, uint16_t payload, ByteCursor* r, BridgePacket* p) {
  p->type = BridgeMessage::kPose;
  VRG_RETURN_IF_ERROR(ExpectPayload(payload, BridgeMessage::kPose, kPoseBytes));
  const size_t flags_at = kBridgeHeaderBytes + kPoseBytes - 4;
  uint32_t flags = 0;
  std::memcpy(&flags, data + flags_at, 4);
  p->pose.world_from_device.translation = GetVec(r, "position");
  p->pose.world_from_device.rotation =
      GetQuat(r, "orientation", (flags & kBridgeOrientationValid) != 0);
  p->pose.linear_velocity_mps = GetVec(r, "linear_velocity");
  p->pose.angular_velocity_radps = GetVec(r, "angular_velocity");
  p->pose.flags = r->Get<uint32_t>("flags");
  return Status::Ok();
}

Status ParseHand(const uint8_t* data, uint16_t payload, ByteCursor* r, BridgePacket* p) {
  p->type = BridgeMessage::kHand;
  VRG_RETURN_IF_ERROR(ExpectPayload(payload, BridgeMessage::kHand, kHandBytes));
  const uint8_t side = r->Get<uint8_t>("hand.side");
  if (side > 1) return Fail("byte 32 (hand.side): " + std::to_string(side) + ", not 0 or 1");
  p->hand_side = static_cast<HandSide>(side);
  const uint8_t joint_set = r->Get<uint8_t>("hand.joint_set"),
                count = r->Get<uint8_t>("hand.count");
  if (joint_set != kOpenXr26 || count != kNumHandJoints) {
    return Fail("byte 33 (hand.joint_set): only OpenXR-26 (set 1, 26 joints) is defined");
  }
  p->hand.active = r->Get<uint8_t>("hand.active") != 0;
  const size_t flags_at = kBridgeHeaderBytes + 4 + kNumHandJoints * kJointBytes;
  for (int k = 0; k < kNumHandJoints; ++k) {
    HandJointPose& j = p->hand.joints[k];
    const uint8_t f = data[flags_at + k];
    j.position_valid = f & 1;
    j.orientation_valid = f & 2;
    j.tracked = f & 4;
    j.world_from_joint.translation = GetVec(r, "hand.joint.position");
    j.world_from_joint.rotation = GetQuat(r, "hand.joint.orientation", j.orientation_valid);
    j.radius_m = GetF32(r, "hand.joint.radius");
  }
  p->hand.world_from_wrist = p->hand.joints[kWrist].world_from_joint;
  return Status::Ok();
}

Status ParseStreamInfo(const uint8_t* data, uint16_t payload, ByteCursor* r, BridgePacket* p) {
  p->type = BridgeMessage::kStreamInfo;
  if (payload < 2) return Fail("byte 14 (payload_length): stream_info needs at least 2");
  const uint8_t role = r->Get<uint8_t>("stream_info.role"),
                length = r->Get<uint8_t>("stream_info.name_length");
  if (role > static_cast<uint8_t>(BridgeRole::kRightWrist)) {
    return Fail("byte 32 (stream_info.role): unknown role " + std::to_string(role));
  }
  if (length > kMaxNameBytes || 2u + length != payload) {
    return Fail("byte 33 (stream_info.name_length): " + std::to_string(length) +
                " does not fit the payload");
  }
  p->info.role = static_cast<BridgeRole>(role);
  p->info.name.assign(reinterpret_cast<const char*>(data) + kBridgeHeaderBytes + 2, length);
  return Status::Ok();
}

Status ParseGlove(const uint8_t* data, uint16_t payload, ByteCursor* r, BridgePacket* p) {
  p->type = BridgeMessage::kGlove;
  VRG_RETURN_IF_ERROR(ExpectPayload(payload, BridgeMessage::kGlove, kGloveBytes));
  const uint8_t side = r->Get<uint8_t>("glove.side");
  if (side > 1) return Fail("byte 32 (glove.side): " + std::to_string(side) + ", not 0 or 1");
  p->glove.side = static_cast<HandSide>(side);
  const uint8_t bone_set = r->Get<uint8_t>("glove.bone_set"),
                count = r->Get<uint8_t>("glove.count");
  if (bone_set != kGlove15 || count != kGloveBones) {
    return Fail(
        "byte 33 (glove.bone_set): only the 15-bone glove set (set 2, 15 bones) is "
        "defined");
  }
  p->glove.active = r->Get<uint8_t>("glove.active") != 0;
  for (Quatd& q : p->glove.wrist_from_bone)
    q = GetQuat(r, "glove.bone.orientation", p->glove.active);
  p->glove.battery = static_cast<float>(GetF32(r, "glove.battery"));
  p->glove.signal = r->Get<int16_t>("glove.signal");
  return Status::Ok();
}

// The 32-byte header and the CRC: `r` is left at the payload; the payload's length in `payload`
// and its message type in `type`.
Status ParseHeader(const uint8_t* data, size_t size, ByteCursor* r, BridgePacket* p, uint16_t* type,
                   uint16_t* payload) {
  if (std::memcmp(data, kMagic, 4) != 0) return Fail("byte 0 (magic): not \"VRGB\"");
  const uint16_t version = r->Get<uint16_t>("version");
  if (version != kBridgeVersion) {
    return Fail("byte 4 (version): " + std::to_string(version) + ", this build reads 1");
  }
  *type = r->Get<uint16_t>("type");
  p->sequence = r->Get<uint32_t>("sequence");
  p->stream = r->Get<uint16_t>("stream");
  *payload = r->Get<uint16_t>("payload_length");
  p->sender_time_ns = r->Get<int64_t>("sender_time_ns");
  p->source_time = r->Get<uint64_t>("source_time");
  if (kBridgeHeaderBytes + *payload + 4 != size) {
    return Fail("byte 14 (payload_length): " + std::to_string(*payload) + " does not match the " +
                std::to_string(size) + "-byte datagram");
  }
  uint32_t crc = 0;
  std::memcpy(&crc, data + size - 4, 4);
  const uint32_t want = static_cast<uint32_t>(crc32(0L, data, static_cast<uInt>(size - 4)));
  if (crc != want) return Fail("byte " + std::to_string(size - 4) + " (crc32): mismatch");
  // A monotonic clock in ns: never negative, and below 2^62 (146 years) so that differences with
  // the host's clock cannot overflow (found by fuzz_bridge_receiver).
  if (p->sender_time_ns < 0 || p->sender_time_ns >= (int64_t{1} << 62)) {
    return Fail("byte 16 (sender_time_ns): " + std::to_string(p->sender_time_ns) +
                " is not a monotonic time in [0, 2^62) ns");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<BridgePacket> ParseBridgePacket(const uint8_t* data, size_t size) {
  if (size < kBridgeHeaderBytes + 4) {
    return Fail(std::to_string(size) + " bytes, shorter than a header and CRC (36)");
  }
  ByteCursor r(data + 4, size - 4, 4, "packet");
  BridgePacket p;
  uint16_t type = 0, payload = 0;
  VRG_RETURN_IF_ERROR(ParseHeader(data, size, &r, &p, &type, &payload));
  switch (type) {
    case static_cast<uint16_t>(BridgeMessage::kPose):
      VRG_RETURN_IF_ERROR(ParsePose(data, payload, &r, &p));
      break;
    case static_cast<uint16_t>(BridgeMessage::kHand):
      VRG_RETURN_IF_ERROR(ParseHand(data, payload, &r, &p));
      break;
    case static_cast<uint16_t>(BridgeMessage::kStreamInfo):
      VRG_RETURN_IF_ERROR(ParseStreamInfo(data, payload, &r, &p));
      break;
    case static_cast<uint16_t>(BridgeMessage::kGlove):
      VRG_RETURN_IF_ERROR(ParseGlove(data, payload, &r, &p));
      break;
    default:
      return Fail("byte 6 (type): unknown message type " + std::to_string(type));
  }
  if (!r.error().empty()) return Fail(r.error());
  return p;
}

}  // namespace vrg
