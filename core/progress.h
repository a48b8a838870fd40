// Progress for long work (COLMAP's "Processed frame [i/n]"): an in-place bar when the output is a
// terminal, plain lines (at most one per `min_line_interval_ns`, plus the last) when it is not, so
// that logs from cluster jobs stay readable.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "core/time.h"

namespace vrg {

class ProgressReporter {
 public:
  enum class Mode { kAuto, kBar, kLines, kQuiet };

  struct Options {
    Mode mode = Mode::kAuto;       // kAuto: kBar if stderr is a terminal, kLines otherwise
    std::ostream* out = nullptr;   // nullptr: std::cerr
    const Clock* clock = nullptr;  // nullptr: the monotonic clock
    int64_t min_line_interval_ns = 2 * kNsPerS;  // kLines: throttle between lines
    int bar_width = 30;                          // kBar: characters of the bar
  };

  // `what` names the unit in messages ("frames", "garments"). A total of kUnknownTotal counts
  // items without a percentage or an estimate (work whose length is decided as it runs).
  static constexpr int64_t kUnknownTotal = -1;
  ProgressReporter(std::string title, int64_t total, std::string what);
  ProgressReporter(std::string title, int64_t total, std::string what, const Options& options);
  ~ProgressReporter();

  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // The total once it is known exactly (e.g. after an estimate).
  void SetTotal(int64_t total);
  // Marks `n` more items done.
  void Advance(int64_t n = 1);
  // Prints the final line, ending "done" when every item was done and "stopped" otherwise
  // (idempotent; also called by the destructor).
  void Finish();

  int64_t done() const { return done_; }
  Mode mode() const { return mode_; }

 private:
  void Print(bool final_line);

  std::string title_;
  std::string what_;
  int64_t total_;
  int64_t done_ = 0;
  Mode mode_;
  std::ostream* out_;
  MonotonicClock default_clock_;
  const Clock* clock_;
  int64_t min_line_interval_ns_;
  int bar_width_;
  int64_t start_ns_;
  int64_t last_print_ns_ = -1;
  bool finished_ = false;
};

}  // namespace vrg
