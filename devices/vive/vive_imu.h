// The Vive-family IMU input report (id 0x20, 52 bytes: three samples of accelerometer, gyroscope,
// 48 MHz timestamp and sequence number; as Monado's and OpenHMD's Vive drivers decode it), as pure
// functions over
// bytes, and the decoder that de-duplicates the round-robin samples by sequence number, unwraps the
// 32-bit tick counter to 64-bit nanoseconds and counts lost samples.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace vrg {

struct ViveImuRawSample {
  std::array<int16_t, 3> accel{}, gyro{};
  uint32_t ticks = 0;  // 48 MHz device clock
  uint8_t seq = 0;
};

constexpr size_t kViveImuReportSize = 52;
constexpr double kViveTicksPerSecond = 48e6;

// Errors: "byte N: ..." (a wrong report id or length).
StatusOr<std::array<ViveImuRawSample, 3>> ParseViveImuReport(std::string_view report);

struct ViveImuSample {
  int64_t device_ns = 0;  // unwrapped device clock
  ViveImuRawSample raw;
};

class ViveImuDecoder {
 public:
  // Appends the report's new samples (oldest first) to `out`.
  Status Add(std::string_view report, std::vector<ViveImuSample>* out);
  int64_t lost_samples() const { return lost_; }
  int64_t duplicate_reports() const { return duplicates_; }

 private:
  bool started_ = false;
  uint8_t last_seq_ = 0;
  uint32_t last_ticks_ = 0;
  uint32_t spacing_ = 0;  // ticks between the last two consecutive samples (0: none yet)
  uint64_t ticks64_ = 0;
  int64_t lost_ = 0, duplicates_ = 0;
};

// Accelerometer full scale for feature report 0x01's accel range index (2 * 2^a g), and gyro full
// scale (250 * 2^g deg/s); indices above 4 are invalid.
StatusOr<double> ViveAccelRangeG(int index);
StatusOr<double> ViveGyroRangeDps(int index);

}  // namespace vrg
