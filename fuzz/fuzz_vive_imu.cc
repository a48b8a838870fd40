// libFuzzer target: the Vive IMU report parser and decoder (devices/vive/vive_imu.h), fed the input
// as one report and as a stream of 52-byte reports.
#include <cstdint>
#include <string_view>
#include <vector>

#include "devices/vive/vive_imu.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  (void)vrg::ParseViveImuReport(all);
  vrg::ViveImuDecoder decoder;
  std::vector<vrg::ViveImuSample> samples;
  for (size_t at = 0; at + vrg::kViveImuReportSize <= size; at += vrg::kViveImuReportSize) {
    (void)decoder.Add(all.substr(at, vrg::kViveImuReportSize), &samples);
  }
  return 0;
}
