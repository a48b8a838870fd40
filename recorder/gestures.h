// Gestures from tracked hand joints, as VR-Garment's volunteers use them, debounced into session
// commands:
//   right index-point  -> start recording        left index-point -> discard the take
//   both index-points  -> save and load the next garment
//   right fist         -> next garment           left fist        -> previous garment
// A finger's straightness is |tip - metacarpal| over the length of its bone chain (1 = straight,
// about 0.5 curled into the palm). A shape must be held for `hold_s` to fire, fires once, and
// re-arms only after the hands leave it, so a held fist does not skip through the queue.
// Desktop operators use the keys of CommandForKey instead.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "core/hand_pose.h"
#include "core/status.h"

namespace vrg {

enum class Gesture { kNone, kIndexPoint, kFist };
const char* GestureName(Gesture g);

enum class SessionCommand {
  kNone,
  kStartRecording,
  kDiscard,
  kSaveAndNext,
  kNextGarment,
  kPreviousGarment,
};
const char* SessionCommandName(SessionCommand c);  // "start_recording", ...

struct GestureOptions {
  double straight_min = 0.85;  // a finger at least this straight is extended; (0, 1]
  double curled_max = 0.7;     // ... at most this straight is curled; (0, straight_min)
  double hold_s = 0.4;         // a shape must be held this long to fire; [0, 5]
  Status Check() const;
};

// Straightness of finger f (0 index, 1 middle, 2 ring, 3 little); nullopt when a joint of it is
// not position-valid.
std::optional<double> FingerStraightness(const HandInput& hand, int finger);
Gesture ClassifyGesture(const HandInput& hand, const GestureOptions& options);

// The command for a pair of hand gestures, before debouncing.
SessionCommand CommandForGestures(Gesture left, Gesture right);
// Keyboard fallback: 's' start, 'd' discard, 'n' save and next, ']' next garment, '[' previous.
SessionCommand CommandForKey(char key);

class GestureRecognizer {
 public:
  explicit GestureRecognizer(const GestureOptions& options) : options_(options) {}
  // Feeds both hands at `time_ns` (monotonic); returns a command when one fires.
  SessionCommand Update(const std::array<HandInput, 2>& hands, int64_t time_ns);
  std::array<Gesture, 2> last_gestures() const { return last_; }

 private:
  GestureOptions options_;
  SessionCommand candidate_ = SessionCommand::kNone;
  int64_t since_ns_ = 0;
  bool armed_ = true;
  std::array<Gesture, 2> last_{Gesture::kNone, Gesture::kNone};
};

}  // namespace vrg
