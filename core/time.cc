#include "core/time.h"

#include <cmath>
#include <ctime>

namespace vrg {

int64_t SecondsToNs(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e9)); }

int64_t MonotonicNowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void MonotonicClock::SleepUntilNs(int64_t deadline_ns) {
  while (true) {
    const int64_t now_ns = MonotonicNowNs();
    if (now_ns >= deadline_ns) return;
    const int64_t wait_ns = deadline_ns - now_ns;
    timespec ts{static_cast<time_t>(wait_ns / kNsPerS), static_cast<long>(wait_ns % kNsPerS)};
    nanosleep(&ts, nullptr);
  }
}

}  // namespace vrg
