// A simple kinematic hand for scripted input: the 26 OpenXR joints placed in the wrist frame for a
// given pinch aperture. Scripted episodes drive the simulator through the same HandInput and the
// same fingertip grasping as tracked hands do.
//
// Wrist frame (OpenXR convention): -z points along the fingers, +y out of the back of the hand (the
// palm faces -y), +x to the right. The thumb is on the -x side of a right hand, +x of a left hand.
#pragma once

#include "core/hand_pose.h"

namespace vrg {

// Where thumb and index tips meet, in the wrist frame (m).
Vec3d PinchPointInWrist();

// Joints for `world_from_wrist` with the thumb and index tips `pinch_aperture_m` apart (clamped
// to [0, 0.12]), all valid and tracked.
HandInput MakeScriptedHand(HandSide side, const Rigid3d& world_from_wrist, double pinch_aperture_m,
                           int64_t time_ns);

// Hand shapes for gestures (recorder/gestures.h): all fingers straight, only the index straight
// (the others curled into the palm), or all curled (a fist). The thumb rests beside the index.
enum class HandShape { kOpen, kIndexPoint, kFist };
HandInput MakeGestureHand(HandSide side, const Rigid3d& world_from_wrist, HandShape shape,
                          int64_t time_ns);

}  // namespace vrg
