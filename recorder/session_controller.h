// The session's state machine over the garment queue, driven by commands (gestures, keys, or the
// scripted pilot): idle on a garment -> start recording -> save (and load the next) or discard
// (and reload the same garment). Pure logic; the session performs the actions it returns.
#pragma once

#include <vector>

#include "recorder/gestures.h"

namespace vrg {

class SessionController {
 public:
  enum class State { kIdle, kRecording, kFinished };
  enum class Action { kStartTake, kSaveTake, kDiscardTake, kLoadGarment };

  explicit SessionController(int queue_size, int start = 0);

  // Applies one command; returns what the session must do, in order (empty: ignored, e.g.
  // "next garment" while recording). kLoadGarment refers to current() after the call.
  std::vector<Action> Apply(SessionCommand command);

  State state() const { return state_; }
  int current() const { return current_; }
  int queue_size() const { return size_; }

 private:
  int size_;
  int current_;
  State state_;
};

const char* SessionStateName(SessionController::State s);

}  // namespace vrg
