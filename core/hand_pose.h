// The tracked hand every input source produces (OpenXR XR_EXT_hand_tracking layout): a wrist pose
// and 26 joints, each with position, orientation, radius and validity flags, in the world frame
// (metres, y-up). Devices, the pose bridge, the scripted volunteer, the simulator and recordings
// all use this one type.
#pragma once

#include <array>
#include <cstdint>

#include "core/rigid3.h"

namespace vrg {

// XrHandJointEXT order.
enum HandJoint : int {
  kPalm = 0,
  kWrist = 1,
  kThumbMetacarpal = 2,
  kThumbProximal = 3,
  kThumbDistal = 4,
  kThumbTip = 5,
  kIndexMetacarpal = 6,
  kIndexProximal = 7,
  kIndexIntermediate = 8,
  kIndexDistal = 9,
  kIndexTip = 10,
  kMiddleMetacarpal = 11,
  kMiddleProximal = 12,
  kMiddleIntermediate = 13,
  kMiddleDistal = 14,
  kMiddleTip = 15,
  kRingMetacarpal = 16,
  kRingProximal = 17,
  kRingIntermediate = 18,
  kRingDistal = 19,
  kRingTip = 20,
  kLittleMetacarpal = 21,
  kLittleProximal = 22,
  kLittleIntermediate = 23,
  kLittleDistal = 24,
  kLittleTip = 25,
};
constexpr int kNumHandJoints = 26;

enum class HandSide : int { kLeft = 0, kRight = 1 };
inline const char* HandSideName(HandSide side) {
  return side == HandSide::kLeft ? "left" : "right";
}

struct HandJointPose {
  Rigid3d world_from_joint;  // position = translation (m)
  double radius_m = 0.01;
  bool position_valid = false;
  bool orientation_valid = false;
  bool tracked = false;  // false: inferred or stale
};

struct HandInput {
  int64_t time_ns = 0;  // monotonic time the pose refers to
  bool active = false;  // false: no data for this hand (then nothing below is used)
  Rigid3d world_from_wrist;
  std::array<HandJointPose, kNumHandJoints> joints;

  const Vec3d& JointPosition(HandJoint j) const { return joints[j].world_from_joint.translation; }
};

// The headset's pose (the viewer's eye), as sources report it and recordings store it.
struct HeadsetPose {
  bool valid = false;
  Rigid3d world_from_head;  // metres, y-up
};

}  // namespace vrg
