// What a usbmon capture of a Vive-family device holds, decoded through the same parsers the
// driver uses: per USB device, its IMU stream (report 0x20: reports, distinct samples, rate,
// sequence gaps, |acceleration| at rest), its IMU range (feature report 0x01, or inferred from
// gravity when the capture lacks the reply) and its configuration (feature reports 0x11,
// inflated and parsed). `vrgarment devices replay --pcap FILE` prints this.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "devices/hid/usbmon_pcap.h"
#include "devices/vive/vive_config.h"

namespace vrg {

struct ViveDeviceSummary {
  int bus = 0, device = 0;
  // IMU (report 0x20 on an interrupt-IN endpoint); imu_endpoint -1 when the device has none.
  int imu_endpoint = -1;
  int64_t imu_reports = 0, imu_samples = 0;
  int64_t sequence_gaps = 0;  // samples the sequence numbers say were never delivered
  int64_t duplicate_reports = 0;
  double sample_rate_hz = 0;  // nominal: 1 / median spacing of the device clock
  double mean_rate_hz = 0;    // samples over the device-clock span (lower when the capture pauses)
  // Intervals longer than 1.5 median spacings, and the samples they would have held: what the
  // 8-bit sequence number cannot see (a gap of 256 or more samples wraps it).
  int64_t time_gaps = 0, time_gap_samples = 0;
  double accel_range_g = 0;           // full scale
  std::string accel_range_source;     // "feature_0x01", "inferred_from_gravity" or "" (no IMU)
  double accel_rest_mps2_median = 0;  // calibrated |acc| over the quieter half of the samples
  // Configuration (feature reports 0x11).
  int config_chunks = 0;
  size_t config_compressed_bytes = 0, config_json_bytes = 0;
  std::optional<ViveConfig> config;
  std::string config_error;  // why the configuration could not be read, if chunks were seen
  // All of the above; model_number, serial, device_class and photodiodes from the config ("" and
  // 0 without one); config_error only when set.
  nlohmann::json ToJson() const;
};

std::vector<ViveDeviceSummary> SummarizeViveCapture(const UsbCapture& capture);

// A capture's interrupt-IN streams (`vrgarment devices pcap`): completions per (bus, device,
// endpoint) by report id, and for a stream with Vive IMU reports (0x20) what they decode to.
struct UsbStreamSummary {
  int bus = 0, device = 0, endpoint = 0;
  std::map<int, int64_t> report_ids;  // report id -> completions
  struct ViveImu {
    int64_t samples = 0, lost_samples = 0, duplicate_reports = 0;
    double seconds = 0, rate_hz = 0;  // device-clock span, samples over it
  };
  std::optional<ViveImu> vive_imu;
  nlohmann::json ToJson() const;
};
std::vector<UsbStreamSummary> SummarizeUsbStreams(const UsbCapture& capture);

}  // namespace vrg
