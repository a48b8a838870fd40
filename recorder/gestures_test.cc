#include "recorder/gestures.h"

#include <gtest/gtest.h>

#include "recorder/session_controller.h"
#include "sim/cloth/hand_model.h"

namespace vrg {
namespace {

Rigid3d Wrist(double x) {
  Rigid3d w;
  w.translation = {x, 1.2, 0.1};
  w.rotation = Quatd::FromAxisAngle({0.3, 1, 0.2}, 0.7);  // any orientation
  return w;
}

HandInput Shape(HandSide side, HandShape shape) {
  return MakeGestureHand(side, Wrist(side == HandSide::kLeft ? -0.3 : 0.3), shape, 0);
}

TEST(Gestures, ClassifiesShapesOfBothHands) {
  const GestureOptions o;
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    EXPECT_EQ(ClassifyGesture(Shape(side, HandShape::kIndexPoint), o), Gesture::kIndexPoint);
    EXPECT_EQ(ClassifyGesture(Shape(side, HandShape::kFist), o), Gesture::kFist);
    EXPECT_EQ(ClassifyGesture(Shape(side, HandShape::kOpen), o), Gesture::kNone);
    // The scripted volunteer's pinching hand is no gesture at any aperture.
    for (double a : {0.0, 0.01, 0.07}) {
      EXPECT_EQ(ClassifyGesture(MakeScriptedHand(side, Wrist(0), a, 0), o), Gesture::kNone);
    }
  }
  const std::optional<double> curled =
      FingerStraightness(Shape(HandSide::kRight, HandShape::kFist), 1);
  ASSERT_TRUE(curled.has_value());
  EXPECT_LT(*curled, 0.6);
  // Untracked joints or an absent hand: no gesture.
  HandInput h = Shape(HandSide::kRight, HandShape::kFist);
  h.joints[kRingTip].position_valid = false;
  EXPECT_EQ(ClassifyGesture(h, o), Gesture::kNone);
  h = Shape(HandSide::kRight, HandShape::kFist);
  h.active = false;
  EXPECT_EQ(ClassifyGesture(h, o), Gesture::kNone);
}

// Feeds (left, right) shapes for `seconds` at 90 Hz; returns the commands that fired.
std::vector<SessionCommand> Hold(GestureRecognizer* g, HandShape left, HandShape right,
                                 double seconds, int64_t* t_ns) {
  std::vector<SessionCommand> fired;
  const std::array<HandInput, 2> hands = {Shape(HandSide::kLeft, left),
                                          Shape(HandSide::kRight, right)};
  for (int k = 0; k < static_cast<int>(seconds * 90); ++k) {
    *t_ns += 11'111'111;
    const SessionCommand c = g->Update(hands, *t_ns);
    if (c != SessionCommand::kNone) fired.push_back(c);
  }
  return fired;
}

TEST(Gestures, DebouncedCommands) {
  GestureRecognizer g{GestureOptions{}};
  int64_t t = 0;
  using S = HandShape;
  using C = SessionCommand;
  // Too short to fire.
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kIndexPoint, 0.2, &t).empty());
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kOpen, 0.2, &t).empty());
  // Held: fires once, not again while held.
  EXPECT_EQ(Hold(&g, S::kOpen, S::kIndexPoint, 2.0, &t), std::vector<C>{C::kStartRecording});
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kOpen, 0.1, &t).empty());
  EXPECT_EQ(Hold(&g, S::kOpen, S::kFist, 1.0, &t), std::vector<C>{C::kNextGarment});
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kOpen, 0.1, &t).empty());
  EXPECT_EQ(Hold(&g, S::kFist, S::kOpen, 1.0, &t), std::vector<C>{C::kPreviousGarment});
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kOpen, 0.1, &t).empty());
  // Both index-points, the left raised a moment before the right: save, never discard; lowering
  // the right hand first afterwards does not discard either.
  EXPECT_TRUE(Hold(&g, S::kIndexPoint, S::kOpen, 0.15, &t).empty());
  EXPECT_EQ(Hold(&g, S::kIndexPoint, S::kIndexPoint, 1.0, &t), std::vector<C>{C::kSaveAndNext});
  EXPECT_TRUE(Hold(&g, S::kIndexPoint, S::kOpen, 1.0, &t).empty());
  EXPECT_TRUE(Hold(&g, S::kOpen, S::kOpen, 0.1, &t).empty());
  EXPECT_EQ(Hold(&g, S::kIndexPoint, S::kOpen, 1.0, &t), std::vector<C>{C::kDiscard});
}

TEST(Gestures, KeyboardFallback) {
  EXPECT_EQ(CommandForKey('s'), SessionCommand::kStartRecording);
  EXPECT_EQ(CommandForKey('d'), SessionCommand::kDiscard);
  EXPECT_EQ(CommandForKey('n'), SessionCommand::kSaveAndNext);
  EXPECT_EQ(CommandForKey(']'), SessionCommand::kNextGarment);
  EXPECT_EQ(CommandForKey('['), SessionCommand::kPreviousGarment);
  EXPECT_EQ(CommandForKey('x'), SessionCommand::kNone);
}

TEST(SessionController, QueueAndTakes) {
  using A = SessionController::Action;
  using C = SessionCommand;
  using St = SessionController::State;
  SessionController s(3);
  EXPECT_TRUE(s.Apply(C::kPreviousGarment).empty());  // already at the first garment
  EXPECT_TRUE(s.Apply(C::kSaveAndNext).empty());      // nothing recorded yet
  EXPECT_EQ(s.Apply(C::kNextGarment), std::vector<A>{A::kLoadGarment});
  EXPECT_EQ(s.current(), 1);
  EXPECT_EQ(s.Apply(C::kPreviousGarment), std::vector<A>{A::kLoadGarment});
  EXPECT_EQ(s.current(), 0);
  EXPECT_EQ(s.Apply(C::kStartRecording), std::vector<A>{A::kStartTake});
  EXPECT_EQ(s.state(), St::kRecording);
  EXPECT_TRUE(s.Apply(C::kNextGarment).empty());  // finish the take first
  EXPECT_TRUE(s.Apply(C::kStartRecording).empty());
  EXPECT_EQ(s.Apply(C::kDiscard), (std::vector<A>{A::kDiscardTake, A::kLoadGarment}));
  EXPECT_EQ(s.current(), 0);
  EXPECT_EQ(s.state(), St::kIdle);
  s.Apply(C::kStartRecording);
  EXPECT_EQ(s.Apply(C::kSaveAndNext), (std::vector<A>{A::kSaveTake, A::kLoadGarment}));
  EXPECT_EQ(s.current(), 1);
  s.Apply(C::kNextGarment);
  s.Apply(C::kStartRecording);
  EXPECT_EQ(s.Apply(C::kSaveAndNext), std::vector<A>{A::kSaveTake});
  EXPECT_EQ(s.state(), St::kFinished);
  EXPECT_TRUE(s.Apply(C::kStartRecording).empty());
}

}  // namespace
}  // namespace vrg
