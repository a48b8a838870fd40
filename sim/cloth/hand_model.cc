#include "sim/cloth/hand_model.h"

#include <algorithm>

namespace vrg {
namespace {

constexpr double kTipRadius = 0.008;
constexpr double kJointRadius = 0.01;
constexpr double kPalmRadius = 0.03;

}  // namespace

Vec3d PinchPointInWrist() { return {0, -0.05, -0.11}; }

HandInput MakeScriptedHand(HandSide side, const Rigid3d& world_from_wrist, double pinch_aperture_m,
                           int64_t time_ns) {
  const double a = std::clamp(pinch_aperture_m, 0.0, 0.12);
  // +1 if the thumb is on the +x side (left hand).
  const double thumb_side = side == HandSide::kLeft ? 1.0 : -1.0;
  const Vec3d pinch = PinchPointInWrist();
  // Finger base (metacarpal) and tip positions in the wrist frame.
  struct Finger {
    HandJoint first;
    Vec3d base, tip;
  };
  const Finger fingers[5] = {
      {kThumbMetacarpal,
       {thumb_side * 0.025, -0.015, -0.02},
       pinch + Vec3d(thumb_side * a / 2, 0, 0)},
      {kIndexMetacarpal, {0, -0.005, -0.03}, pinch - Vec3d(thumb_side * a / 2, 0, 0)},
      {kMiddleMetacarpal,
       {-thumb_side * 0.015, -0.005, -0.03},
       {-thumb_side * 0.025, -0.03, -0.08}},
      {kRingMetacarpal, {-thumb_side * 0.03, -0.005, -0.03}, {-thumb_side * 0.04, -0.03, -0.075}},
      {kLittleMetacarpal,
       {-thumb_side * 0.045, -0.005, -0.025},
       {-thumb_side * 0.055, -0.025, -0.065}},
  };

  HandInput h;
  h.time_ns = time_ns;
  h.active = true;
  h.world_from_wrist = world_from_wrist;
  auto set = [&](int joint, const Vec3d& in_wrist, double radius) {
    HandJointPose& j = h.joints[joint];
    j.world_from_joint = {world_from_wrist.rotation, world_from_wrist * in_wrist};
    j.radius_m = radius;
    j.position_valid = j.orientation_valid = j.tracked = true;
  };
  set(kPalm, {0, -0.01, -0.05}, kPalmRadius);
  set(kWrist, {0, 0, 0}, kJointRadius);
  for (const Finger& f : fingers) {
    // The thumb has 4 joints (metacarpal .. tip), the fingers 5; spread them from base to tip.
    const int n = f.first == kThumbMetacarpal ? 4 : 5;
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / (n - 1);
      set(f.first + k, f.base + (f.tip - f.base) * t, k == n - 1 ? kTipRadius : kJointRadius);
    }
  }
  return h;
}

HandInput MakeGestureHand(HandSide side, const Rigid3d& world_from_wrist, HandShape shape,
                          int64_t time_ns) {
  // Start from an open hand (thumb and index 6 cm apart), then bend the fingers that curl: the
  // proximal bone points forward, the next ones fold down and back towards the palm.
  HandInput h = MakeScriptedHand(side, world_from_wrist, 0.06, time_ns);
  const double thumb_side = side == HandSide::kLeft ? 1.0 : -1.0;
  const HandJoint firsts[4] = {kIndexMetacarpal, kMiddleMetacarpal, kRingMetacarpal,
                               kLittleMetacarpal};
  const double lateral[4] = {0, -0.015, -0.03, -0.045};
  for (int f = 0; f < 4; ++f) {
    const Vec3d base(thumb_side * lateral[f], -0.005, -0.03);
    const bool curl = shape == HandShape::kFist || (shape == HandShape::kIndexPoint && f > 0);
    Vec3d p[5];
    p[0] = base;
    if (curl) {
      p[1] = base + Vec3d(0, -0.005, -0.04);
      p[2] = p[1] + Vec3d(0, -0.025, -0.01);
      p[3] = p[2] + Vec3d(0, -0.02, 0.015);
      p[4] = p[3] + Vec3d(0, -0.005, 0.02);
    } else {
      for (int k = 1; k < 5; ++k) p[k] = base + Vec3d(0, -0.004 * k, -0.025 * k);
    }
    for (int k = 0; k < 5; ++k) {
      h.joints[firsts[f] + k].world_from_joint.translation = world_from_wrist * p[k];
    }
  }
  return h;
}

}  // namespace vrg
