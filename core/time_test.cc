#include "core/time.h"

#include <gtest/gtest.h>

namespace vrg {
namespace {

TEST(TimeTest, MonotonicClockNeverGoesBack) {
  int64_t prev_ns = MonotonicNowNs();
  for (int i = 0; i < 1000; ++i) {
    const int64_t now_ns = MonotonicNowNs();
    EXPECT_GE(now_ns, prev_ns);
    prev_ns = now_ns;
  }
}

TEST(TimeTest, SleepUntilReachesDeadline) {
  MonotonicClock clock;
  const int64_t deadline_ns = clock.NowNs() + 2 * kNsPerMs;
  clock.SleepUntilNs(deadline_ns);
  EXPECT_GE(clock.NowNs(), deadline_ns);
}

TEST(TimeTest, FakeClockMovesOnlyWhenTold) {
  FakeClock clock(100);
  EXPECT_EQ(clock.NowNs(), 100);
  clock.AdvanceNs(50);
  EXPECT_EQ(clock.NowNs(), 150);
  clock.SleepUntilNs(120);  // in the past: no change
  EXPECT_EQ(clock.NowNs(), 150);
  clock.SleepUntilNs(kNsPerS);
  EXPECT_EQ(clock.NowNs(), kNsPerS);
}

TEST(TimeTest, SecondConversionsRound) {
  EXPECT_EQ(SecondsToNs(1.5), 1'500'000'000);
  EXPECT_EQ(SecondsToNs(0.04), 40'000'000);  // one 25 Hz frame
  EXPECT_DOUBLE_EQ(NsToSeconds(2'500'000'000), 2.5);
}

}  // namespace
}  // namespace vrg
