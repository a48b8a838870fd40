#include "core/progress.h"

#include <gtest/gtest.h>

#include <sstream>

namespace vrg {
namespace {

int CountLines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(ProgressTest, LinesModeThrottlesAndFinishes) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter::Options opts;
  opts.mode = ProgressReporter::Mode::kLines;
  opts.out = &out;
  opts.clock = &clock;
  opts.min_line_interval_ns = kNsPerS;
  {
    ProgressReporter progress("Rendering", 10, "frames", opts);
    for (int i = 0; i < 10; ++i) {
      clock.AdvanceNs(300 * kNsPerMs);  // 10 items over 3 s: about one line per second
      progress.Advance();
    }
  }
  const std::string s = out.str();
  EXPECT_EQ(s.find('\r'), std::string::npos) << "no carriage returns in log mode";
  EXPECT_NE(s.find("Rendering: 10/10 frames 100%"), std::string::npos) << s;
  EXPECT_NE(s.find("done"), std::string::npos);
  EXPECT_GE(CountLines(s), 3);
  EXPECT_LE(CountLines(s), 5);
}

TEST(ProgressTest, BarModeRedrawsInPlace) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter::Options opts;
  opts.mode = ProgressReporter::Mode::kBar;
  opts.out = &out;
  opts.clock = &clock;
  opts.bar_width = 10;
  ProgressReporter progress("Export", 4, "samples", opts);
  progress.Advance(2);
  EXPECT_NE(out.str().find("\rExport [=====>    ]  50% 2/4 samples"), std::string::npos)
      << out.str();
  progress.Advance(2);
  progress.Finish();
  EXPECT_NE(out.str().find("[==========] 100% 4/4 samples"), std::string::npos) << out.str();
  EXPECT_EQ(CountLines(out.str()), 1);
}

TEST(ProgressTest, ExactTotalAfterAnEstimateAndStoppedWork) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter::Options opts;
  opts.mode = ProgressReporter::Mode::kLines;
  opts.out = &out;
  opts.clock = &clock;
  {
    ProgressReporter progress("render", 66, "frames", opts);  // an estimate
    progress.SetTotal(65);
    progress.Advance(65);
  }
  EXPECT_NE(out.str().find("render: 65/65 frames 100% (0.0s, done)"), std::string::npos)
      << out.str();
  out.str("");
  {
    ProgressReporter progress("validate", 10, "videos", opts);
    progress.Advance(4);
  }
  EXPECT_NE(out.str().find("validate: 4/10 videos  40% (0.0s, stopped)"), std::string::npos)
      << out.str();
}

TEST(ProgressTest, UnknownTotalCountsWithoutPercentages) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter::Options opts;
  opts.mode = ProgressReporter::Mode::kLines;
  opts.out = &out;
  opts.clock = &clock;
  opts.min_line_interval_ns = kNsPerS;
  {
    ProgressReporter progress("record", ProgressReporter::kUnknownTotal, "frames", opts);
    for (int i = 0; i < 30; ++i) {
      clock.AdvanceNs(100 * kNsPerMs);
      progress.Advance();
    }
  }
  const std::string s = out.str();
  EXPECT_NE(s.find("record: 1 frames (0.1s)"), std::string::npos) << s;
  EXPECT_NE(s.find("record: 30 frames (3.0s, done)"), std::string::npos) << s;
  EXPECT_EQ(s.find('%'), std::string::npos) << s;
  EXPECT_GE(CountLines(s), 3);
  EXPECT_LE(CountLines(s), 5);
}

TEST(ProgressTest, QuietPrintsNothing) {
  std::ostringstream out;
  ProgressReporter::Options opts;
  opts.mode = ProgressReporter::Mode::kQuiet;
  opts.out = &out;
  {
    ProgressReporter progress("x", 3, "items", opts);
    progress.Advance(3);
  }
  EXPECT_TRUE(out.str().empty());
}

}  // namespace
}  // namespace vrg
