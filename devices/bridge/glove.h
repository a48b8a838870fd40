// Data gloves: finger bone orientations (what VRTRIX and Noitom Hi5 SDKs report: 15 finger bones,
// no positions) composed with a wrist pose (a tracker strapped to the glove) into the 26 OpenXR
// joints the recorder uses, by forward kinematics over a hand skeleton.
//
// Frames follow OpenXR: in the wrist frame -z points along the fingers, +y out of the back of the
// hand (the palm faces -y), +x to the right; a bone's own -z axis points from its joint to the
// next one. The thumb sits on the -x side of a right hand, +x of a left hand.
#pragma once

#include <array>
#include <cstdint>

#include "core/hand_pose.h"
#include "core/rigid3.h"

namespace vrg {

// Bones in SDK order: thumb proximal, intermediate, distal; then index, middle, ring, little,
// each proximal, intermediate, distal. The thumb's three map to OpenXR's thumb metacarpal,
// proximal and distal joints; a finger's to its proximal, intermediate and distal joints (its
// metacarpal is fixed in the palm).
constexpr int kGloveBones = 15;

struct GloveState {
  HandSide side = HandSide::kLeft;
  bool active = false;                               // the glove reports tracked fingers
  std::array<Quatd, kGloveBones> wrist_from_bone{};  // orientations in the wrist frame
  float battery = -1;                                // 0..1; -1 unknown
  int16_t signal = 0;                                // vendor radio strength; 0 unknown
};

// Where each finger starts in the wrist frame and how long its bones are (m), for a right hand
// (a left hand mirrors x). The default is the scripted hand's size (sim/cloth/hand_model.h), so
// that a glove stream made from scripted hands (the reference sender) reproduces their fingertips.
struct GloveSkeleton {
  // Thumb: the metacarpal joint (carpometacarpal) and its three bone lengths.
  Vec3d thumb_base{-0.025, -0.015, -0.02};
  std::array<double, 3> thumb_bones{0.037, 0.037, 0.031};
  // Fingers (index, middle, ring, little): the metacarpal joint, the knuckle (proximal joint),
  // and the proximal, intermediate and distal bone lengths.
  std::array<Vec3d, 4> finger_base{Vec3d{0, -0.005, -0.03}, Vec3d{0.015, -0.005, -0.03},
                                   Vec3d{0.03, -0.005, -0.03}, Vec3d{0.045, -0.005, -0.025}};
  std::array<Vec3d, 4> knuckle{Vec3d{0, -0.007, -0.045}, Vec3d{0.015, -0.007, -0.045},
                               Vec3d{0.03, -0.007, -0.045}, Vec3d{0.045, -0.007, -0.038}};
  std::array<std::array<double, 3>, 4> finger_bones{
      {{0.045, 0.03, 0.025}, {0.03, 0.02, 0.018}, {0.028, 0.018, 0.016}, {0.022, 0.015, 0.013}}};
  // The same hand `scale` times larger (a wearer's hand size against the default).
  GloveSkeleton Scaled(double scale) const;
};

// The 26 joints for a glove on a wrist at `world_from_wrist` (all valid and tracked when the glove
// is active; inactive otherwise), radii as the scripted hand's.
HandInput HandFromGlove(const GloveState& glove, const Rigid3d& world_from_wrist, int64_t time_ns,
                        const GloveSkeleton& skeleton = {});

// The inverse for senders that have joint positions (the reference sender, OpenXR hands): per
// finger the bone orientations whose forward kinematics put the fingertip on the hand's tip joint
// (each joint bent by the same angle, the finger curling towards the palm). Exact when the tip
// is within reach of the skeleton's finger; otherwise the finger points at it, straight.
GloveState GloveFromHand(HandSide side, const HandInput& hand, const GloveSkeleton& skeleton = {});

}  // namespace vrg
