#include "devices/bridge/bridge_protocol.h"

#include <zlib.h>

#include <cmath>
#include <cstring>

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

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>* out) : out_(out) {}
  template <typename T>
  void Put(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // little-endian hosts only (checked in CMake)
    out_->insert(out_->end(), b, b + sizeof(T));
  }
  void F32(double v) { Put(static_cast<float>(v)); }
  void Vec(const Vec3d& v) {
    F32(v.x);
    F32(v.y);
    F32(v.z);
  }
  void Quat(const Quatd& q) {  // x, y, z, w as OpenXR and most SDKs order them
    F32(q.x);
    F32(q.y);
    F32(q.z);
    F32(q.w);
  }

 private:
  std::vector<uint8_t>* out_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, size_t offset) : d_(data), n_(size), o_(offset) {}
  template <typename T>
  T Get() {
    T v{};
    if (o_ + sizeof(T) <= n_) std::memcpy(&v, d_ + o_, sizeof(T));
    o_ += sizeof(T);
    return v;
  }
  size_t offset() const { return o_; }
  // Reads a finite f32; the first bad one is remembered with its offset and field.
  double F32(const char* field) {
    const size_t at = o_;
    const float v = Get<float>();
    if (!std::isfinite(v) && error_.empty()) Fail(at, field, "not a finite number");
    return v;
  }
  Vec3d Vec(const char* field) {
    Vec3d v;
    v.x = F32(field);
    v.y = F32(field);
    v.z = F32(field);
    return v;
  }
  Quatd Quat(const char* field, bool must_be_unit) {
    const size_t at = o_;
    Quatd q;
    q.x = F32(field);
    q.y = F32(field);
    q.z = F32(field);
    q.w = F32(field);
    const double norm = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (must_be_unit && std::abs(norm - 1) > 1e-3 && error_.empty()) {
      Fail(at, field, "not a unit quaternion (norm " + std::to_string(norm) + ")");
    }
    return norm > 0 ? q.Normalized() : Quatd();
  }
  void Fail(size_t at, const std::string& field, const std::string& what) {
    if (error_.empty()) error_ = "byte " + std::to_string(at) + " (" + field + "): " + what;
  }
  const std::string& error() const { return error_; }

 private:
  const uint8_t* d_;
  size_t n_, o_;
  std::string error_;
};

void EncodePose(const BridgePose& p, Writer* w) {
  w->Vec(p.world_from_device.translation);
  w->Quat(p.world_from_device.rotation);
  w->Vec(p.linear_velocity_mps);
  w->Vec(p.angular_velocity_radps);
  w->Put<uint32_t>(p.flags);
}

void EncodeHand(HandSide side, const HandInput& h, Writer* w) {
  w->Put<uint8_t>(static_cast<uint8_t>(side));
  w->Put<uint8_t>(kOpenXr26);
  w->Put<uint8_t>(kNumHandJoints);
  w->Put<uint8_t>(h.active ? 1 : 0);
  for (const HandJointPose& j : h.joints) {
    w->Vec(j.world_from_joint.translation);
    w->Quat(j.world_from_joint.rotation);
    w->F32(j.radius_m);
  }
  for (const HandJointPose& j : h.joints) {
    w->Put<uint8_t>((j.position_valid ? 1 : 0) | (j.orientation_valid ? 2 : 0) |
                    (j.tracked ? 4 : 0));
  }
  w->Put<uint16_t>(0);
}

void EncodeGlove(const GloveState& g, Writer* w) {
  w->Put<uint8_t>(static_cast<uint8_t>(g.side));
  w->Put<uint8_t>(kGlove15);
  w->Put<uint8_t>(kGloveBones);
  w->Put<uint8_t>(g.active ? 1 : 0);
  for (const Quatd& q : g.wrist_from_bone) w->Quat(q);
  w->F32(g.battery);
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
  Writer w(out);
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

StatusOr<BridgePacket> ParseBridgePacket(const uint8_t* data, size_t size) {
  auto fail = [](const std::string& what) {
    return Status::InvalidArgument("bridge packet: " + what);
  };
  if (size < kBridgeHeaderBytes + 4) {
    return fail(std::to_string(size) + " bytes, shorter than a header and CRC (36)");
  }
  if (std::memcmp(data, kMagic, 4) != 0) return fail("byte 0 (magic): not \"VRGB\"");
  Reader r(data, size, 4);
  const uint16_t version = r.Get<uint16_t>();
  if (version != kBridgeVersion) {
    return fail("byte 4 (version): " + std::to_string(version) + ", this build reads 1");
  }
  BridgePacket p;
  const uint16_t type = r.Get<uint16_t>();
  p.sequence = r.Get<uint32_t>();
  p.stream = r.Get<uint16_t>();
  const uint16_t payload = r.Get<uint16_t>();
  p.sender_time_ns = r.Get<int64_t>();
  p.source_time = r.Get<uint64_t>();
  if (kBridgeHeaderBytes + payload + 4 != size) {
    return fail("byte 14 (payload_length): " + std::to_string(payload) + " does not match the " +
                std::to_string(size) + "-byte datagram");
  }
  uint32_t crc = 0;
  std::memcpy(&crc, data + size - 4, 4);
  const uint32_t want = static_cast<uint32_t>(crc32(0L, data, static_cast<uInt>(size - 4)));
  if (crc != want) return fail("byte " + std::to_string(size - 4) + " (crc32): mismatch");
  // A monotonic clock in ns: never negative, and below 2^62 (146 years) so that differences with
  // the host's clock cannot overflow (found by fuzz_bridge_receiver).
  if (p.sender_time_ns < 0 || p.sender_time_ns >= (int64_t{1} << 62)) {
    return fail("byte 16 (sender_time_ns): " + std::to_string(p.sender_time_ns) +
                " is not a monotonic time in [0, 2^62) ns");
  }
  auto expect_payload = [&](size_t bytes) -> Status {
    if (payload == bytes) return Status::Ok();
    return fail("byte 14 (payload_length): " + std::to_string(payload) + " for a " +
                BridgeMessageName(static_cast<BridgeMessage>(type)) + " message, expected " +
                std::to_string(bytes));
  };
  switch (type) {
    case static_cast<uint16_t>(BridgeMessage::kPose): {
      p.type = BridgeMessage::kPose;
      VRG_RETURN_IF_ERROR(expect_payload(kPoseBytes));
      const size_t flags_at = kBridgeHeaderBytes + kPoseBytes - 4;
      uint32_t flags = 0;
      std::memcpy(&flags, data + flags_at, 4);
      p.pose.world_from_device.translation = r.Vec("position");
      p.pose.world_from_device.rotation =
          r.Quat("orientation", (flags & kBridgeOrientationValid) != 0);
      p.pose.linear_velocity_mps = r.Vec("linear_velocity");
      p.pose.angular_velocity_radps = r.Vec("angular_velocity");
      p.pose.flags = r.Get<uint32_t>();
      break;
    }
    case static_cast<uint16_t>(BridgeMessage::kHand): {
      p.type = BridgeMessage::kHand;
      VRG_RETURN_IF_ERROR(expect_payload(kHandBytes));
      const uint8_t side = r.Get<uint8_t>();
      if (side > 1) return fail("byte 32 (hand.side): " + std::to_string(side) + ", not 0 or 1");
      p.hand_side = static_cast<HandSide>(side);
      const uint8_t joint_set = r.Get<uint8_t>(), count = r.Get<uint8_t>();
      if (joint_set != kOpenXr26 || count != kNumHandJoints) {
        return fail("byte 33 (hand.joint_set): only OpenXR-26 (set 1, 26 joints) is defined");
      }
      p.hand.active = r.Get<uint8_t>() != 0;
      const size_t flags_at = kBridgeHeaderBytes + 4 + kNumHandJoints * kJointBytes;
      for (int k = 0; k < kNumHandJoints; ++k) {
        HandJointPose& j = p.hand.joints[k];
        const uint8_t f = data[flags_at + k];
        j.position_valid = f & 1;
        j.orientation_valid = f & 2;
        j.tracked = f & 4;
        j.world_from_joint.translation = r.Vec("hand.joint.position");
        j.world_from_joint.rotation = r.Quat("hand.joint.orientation", j.orientation_valid);
        j.radius_m = r.F32("hand.joint.radius");
      }
      p.hand.world_from_wrist = p.hand.joints[kWrist].world_from_joint;
      break;
    }
    case static_cast<uint16_t>(BridgeMessage::kStreamInfo): {
      p.type = BridgeMessage::kStreamInfo;
      if (payload < 2) return fail("byte 14 (payload_length): stream_info needs at least 2");
      const uint8_t role = r.Get<uint8_t>(), length = r.Get<uint8_t>();
      if (role > static_cast<uint8_t>(BridgeRole::kRightWrist)) {
        return fail("byte 32 (stream_info.role): unknown role " + std::to_string(role));
      }
      if (length > kMaxNameBytes || 2u + length != payload) {
        return fail("byte 33 (stream_info.name_length): " + std::to_string(length) +
                    " does not fit the payload");
      }
      p.info.role = static_cast<BridgeRole>(role);
      p.info.name.assign(reinterpret_cast<const char*>(data) + kBridgeHeaderBytes + 2, length);
      break;
    }
    case static_cast<uint16_t>(BridgeMessage::kGlove): {
      p.type = BridgeMessage::kGlove;
      VRG_RETURN_IF_ERROR(expect_payload(kGloveBytes));
      const uint8_t side = r.Get<uint8_t>();
      if (side > 1) return fail("byte 32 (glove.side): " + std::to_string(side) + ", not 0 or 1");
      p.glove.side = static_cast<HandSide>(side);
      const uint8_t bone_set = r.Get<uint8_t>(), count = r.Get<uint8_t>();
      if (bone_set != kGlove15 || count != kGloveBones) {
        return fail(
            "byte 33 (glove.bone_set): only the 15-bone glove set (set 2, 15 bones) is "
            "defined");
      }
      p.glove.active = r.Get<uint8_t>() != 0;
      for (Quatd& q : p.glove.wrist_from_bone) q = r.Quat("glove.bone.orientation", p.glove.active);
      p.glove.battery = static_cast<float>(r.F32("glove.battery"));
      p.glove.signal = r.Get<int16_t>();
      break;
    }
    default:
      return fail("byte 6 (type): unknown message type " + std::to_string(type));
  }
  if (!r.error().empty()) return fail(r.error());
  return p;
}

}  // namespace vrg
