// The pose bridge wire format, "VRGB" version 1 (spec: schemas/BRIDGE.md): small UDP datagrams
// from a sender on the lab PC (SteamVR/OpenXR, libsurvive, a glove SDK, or our reference sender)
// carrying 6-DoF poses of the headset and trackers, 26-joint OpenXR hands, and data-glove finger
// bones (devices/bridge/glove.h) to combine with wrist trackers.
//
// Encoding and parsing are pure functions over bytes (no sockets, clocks or globals), so every
// case is testable with synthetic packets and fuzzable. All integers and floats are little-endian.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/hand_pose.h"
#include "core/rigid3.h"
#include "core/status.h"
#include "devices/bridge/glove.h"

namespace vrg {

constexpr uint16_t kBridgeVersion = 1;
constexpr size_t kBridgeHeaderBytes = 32;
constexpr size_t kBridgeMaxPacketBytes = 1400;  // fits one Ethernet frame

enum class BridgeMessage : uint16_t {
  kPose = 1,        // one rigid body: headset, tracker, controller
  kHand = 2,        // 26 OpenXR joints of one hand
  kStreamInfo = 3,  // what a stream id is: role + name (serial)
  kGlove = 4,       // 15 finger bone orientations of one data glove, in its wrist frame
};
const char* BridgeMessageName(BridgeMessage type);

// What a stream is; sent by the sender at start and about once a second (datagrams get lost).
// kLeftWrist / kRightWrist: a tracker on a glove whose pose stream is already the wrist joint's
// (the sender applies the tracker-to-wrist mount offset); with that side's glove stream it makes
// the hand.
enum class BridgeRole : uint8_t {
  kHeadset = 0,
  kTracker = 1,
  kLeftHand = 2,
  kRightHand = 3,
  kLeftWrist = 4,
  kRightWrist = 5,
};
const char* BridgeRoleName(BridgeRole role);

// Pose flags (bits of BridgePose::flags).
constexpr uint32_t kBridgePositionValid = 1u << 0;
constexpr uint32_t kBridgeOrientationValid = 1u << 1;
constexpr uint32_t kBridgePositionTracked = 1u << 2;
constexpr uint32_t kBridgeOrientationTracked = 1u << 3;
constexpr uint32_t kBridgeVelocityValid = 1u << 4;

struct BridgePose {
  Rigid3d world_from_device;  // metres, the recorder's world frame (y-up)
  Vec3d linear_velocity_mps;  // world frame
  Vec3d angular_velocity_radps;
  uint32_t flags = 0;
};

struct BridgeStreamInfo {
  BridgeRole role = BridgeRole::kTracker;
  std::string name;  // e.g. "LHR-1A2B3C4D"; at most 64 bytes of UTF-8
};

struct BridgePacket {
  BridgeMessage type = BridgeMessage::kPose;
  uint16_t stream = 0;                   // the sender's id for this device
  uint32_t sequence = 0;                 // per stream, +1 per packet (wraps)
  int64_t sender_time_ns = 0;            // sender's monotonic clock when the sample was taken
  uint64_t source_time = 0;              // the SDK's own timestamp if any (opaque, logged), else 0
  BridgePose pose;                       // kPose
  HandSide hand_side = HandSide::kLeft;  // kHand
  HandInput hand;  // kHand: active, 26 joints, world_from_wrist = the wrist joint; time_ns unset
  BridgeStreamInfo info;  // kStreamInfo
  GloveState glove;       // kGlove
};

// Appends the datagram for `packet` to `out` (header, payload, CRC-32).
void EncodeBridgePacket(const BridgePacket& packet, std::vector<uint8_t>* out);

// Parses one datagram. Errors name the byte offset and the field: bad magic, unknown version or
// type, length mismatch, CRC, non-finite numbers, unnormalised quaternions.
StatusOr<BridgePacket> ParseBridgePacket(const uint8_t* data, size_t size);

}  // namespace vrg
