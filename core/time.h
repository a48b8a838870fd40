// Time conventions: every timestamp is an int64 count of nanoseconds on a monotonic clock and its
// name ends in `_ns` (`frame_ns`, `sample_ns`). Durations are int64 nanoseconds too (`*_ns`) unless
// a name says otherwise (`duration_s` is double seconds). Wall-clock time appears only as
// metadata (`wall_clock_start_utc`), never in arithmetic.
#pragma once

#include <cstdint>

namespace vrg {

constexpr int64_t kNsPerUs = 1000;
constexpr int64_t kNsPerMs = 1000 * kNsPerUs;
constexpr int64_t kNsPerS = 1000 * kNsPerMs;

inline double NsToSeconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
// Rounds to the nearest nanosecond.
int64_t SecondsToNs(double seconds);

// The host's monotonic clock (CLOCK_MONOTONIC), in ns.
int64_t MonotonicNowNs();

// A clock the session loop can be given, so tests can run it on a fake one.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t NowNs() const = 0;
  // Blocks until NowNs() >= deadline_ns (a fake clock jumps there).
  virtual void SleepUntilNs(int64_t deadline_ns) = 0;
};

class MonotonicClock final : public Clock {
 public:
  int64_t NowNs() const override { return MonotonicNowNs(); }
  void SleepUntilNs(int64_t deadline_ns) override;
};

// Time only moves when told to: deterministic tests of time-dependent code.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(int64_t start_ns = 0) : now_ns_(start_ns) {}
  int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(int64_t deadline_ns) override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
  }
  void AdvanceNs(int64_t delta_ns) { now_ns_ += delta_ns; }

 private:
  int64_t now_ns_;
};

}  // namespace vrg
