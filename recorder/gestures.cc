#include "recorder/gestures.h"

#include "core/options.h"
#include "core/time.h"

namespace vrg {

const char* GestureName(Gesture g) {
  switch (g) {
    case Gesture::kNone:
      return "none";
    case Gesture::kIndexPoint:
      return "index_point";
    case Gesture::kFist:
      return "fist";
  }
  return "none";
}

const char* SessionCommandName(SessionCommand c) {
  switch (c) {
    case SessionCommand::kNone:
      return "none";
    case SessionCommand::kStartRecording:
      return "start_recording";
    case SessionCommand::kDiscard:
      return "discard";
    case SessionCommand::kSaveAndNext:
      return "save_and_next";
    case SessionCommand::kNextGarment:
      return "next_garment";
    case SessionCommand::kPreviousGarment:
      return "previous_garment";
  }
  return "none";
}

Status GestureOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(straight_min > 0 && straight_min <= 1,
                                  "GestureOptions.straight_min", "must be in (0, 1]"));
  VRG_RETURN_IF_ERROR(CheckOption(curled_max > 0 && curled_max < straight_min,
                                  "GestureOptions.curled_max", "must be in (0, straight_min)"));
  return CheckOptionRange("GestureOptions.hold_s", hold_s, 0, 5);
}

std::optional<double> FingerStraightness(const HandInput& hand, int finger) {
  const int first = kIndexMetacarpal + 5 * finger;
  double chain = 0;
  for (int k = 0; k < 5; ++k) {
    if (!hand.joints[first + k].position_valid) return std::nullopt;
    if (k > 0)
      chain += Norm(hand.JointPosition(HandJoint(first + k)) -
                    hand.JointPosition(HandJoint(first + k - 1)));
  }
  if (chain < 1e-4) return std::nullopt;
  return Norm(hand.JointPosition(HandJoint(first + 4)) - hand.JointPosition(HandJoint(first))) /
         chain;
}

Gesture ClassifyGesture(const HandInput& hand, const GestureOptions& o) {
  if (!hand.active) return Gesture::kNone;
  double s[4];
  for (int f = 0; f < 4; ++f) {
    const std::optional<double> v = FingerStraightness(hand, f);
    if (!v) return Gesture::kNone;
    s[f] = *v;
  }
  const bool others_curled = s[1] <= o.curled_max && s[2] <= o.curled_max && s[3] <= o.curled_max;
  if (!others_curled) return Gesture::kNone;
  if (s[0] >= o.straight_min) return Gesture::kIndexPoint;
  if (s[0] <= o.curled_max) return Gesture::kFist;
  return Gesture::kNone;
}

SessionCommand CommandForGestures(Gesture left, Gesture right) {
  if (left == Gesture::kIndexPoint && right == Gesture::kIndexPoint)
    return SessionCommand::kSaveAndNext;
  if (left == Gesture::kNone && right == Gesture::kIndexPoint)
    return SessionCommand::kStartRecording;
  if (left == Gesture::kIndexPoint && right == Gesture::kNone) return SessionCommand::kDiscard;
  if (left == Gesture::kNone && right == Gesture::kFist) return SessionCommand::kNextGarment;
  if (left == Gesture::kFist && right == Gesture::kNone) return SessionCommand::kPreviousGarment;
  return SessionCommand::kNone;
}

SessionCommand CommandForKey(char key) {
  switch (key) {
    case 's':
      return SessionCommand::kStartRecording;
    case 'd':
      return SessionCommand::kDiscard;
    case 'n':
      return SessionCommand::kSaveAndNext;
    case ']':
      return SessionCommand::kNextGarment;
    case '[':
      return SessionCommand::kPreviousGarment;
  }
  return SessionCommand::kNone;
}

SessionCommand GestureRecognizer::Update(const std::array<HandInput, 2>& hands, int64_t time_ns) {
  last_ = {ClassifyGesture(hands[0], options_), ClassifyGesture(hands[1], options_)};
  const SessionCommand c = CommandForGestures(last_[0], last_[1]);
  if (c == SessionCommand::kNone) {
    armed_ = true;  // the hands left every command shape
    candidate_ = c;
    return c;
  }
  if (c != candidate_) {
    candidate_ = c;
    since_ns_ = time_ns;
  }
  if (armed_ && time_ns - since_ns_ >= SecondsToNs(options_.hold_s)) {
    armed_ = false;
    return c;
  }
  return SessionCommand::kNone;
}

}  // namespace vrg
