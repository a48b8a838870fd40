#include "recorder/session_controller.h"

namespace vrg {

const char* SessionStateName(SessionController::State s) {
  switch (s) {
    case SessionController::State::kIdle:
      return "idle";
    case SessionController::State::kRecording:
      return "recording";
    case SessionController::State::kFinished:
      return "finished";
  }
  return "idle";
}

SessionController::SessionController(int queue_size, int start)
    : size_(queue_size),
      current_(start),
      state_(start >= queue_size ? State::kFinished : State::kIdle) {}

std::vector<SessionController::Action> SessionController::Apply(SessionCommand c) {
  using A = Action;
  switch (state_) {
    case State::kFinished:
      return {};
    case State::kIdle:
      if (c == SessionCommand::kStartRecording) {
        state_ = State::kRecording;
        return {A::kStartTake};
      }
      if (c == SessionCommand::kNextGarment && current_ + 1 < size_) {
        ++current_;
        return {A::kLoadGarment};
      }
      if (c == SessionCommand::kPreviousGarment && current_ > 0) {
        --current_;
        return {A::kLoadGarment};
      }
      return {};
    case State::kRecording:
      if (c == SessionCommand::kDiscard) {
        state_ = State::kIdle;
        return {A::kDiscardTake, A::kLoadGarment};  // the same garment, fresh
      }
      if (c == SessionCommand::kSaveAndNext) {
        if (current_ + 1 >= size_) {
          state_ = State::kFinished;
          return {A::kSaveTake};
        }
        ++current_;
        state_ = State::kIdle;
        return {A::kSaveTake, A::kLoadGarment};
      }
      return {};  // garment changes wait until the take is saved or discarded
  }
  return {};
}

}  // namespace vrg
