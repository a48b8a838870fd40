// The Vive / Vive Pro IMU driver (after Monado's and OpenHMD's Vive drivers): opens the IMU interface
// through a HidBackend, runs the init sequence (feature report 0x10, then 0x11 chunks until the
// empty one: the configuration JSON; then 0x01: the IMU ranges), starts one reader thread that
// only reads, timestamps and pushes raw reports into an SPSC ring, and decodes on the consumer's
// Poll(): de-duplicated samples with 64-bit device time, calibrated with the ranges and the
// configuration's scale and bias. A read error (unplug) stops the reader and is reported by
// lost(), never a crash. Axis fix-ups per model and the 3-DoF filter: vive/orientation_filter.h,
// vive/imu_headset_source.h.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/vec.h"
#include "devices/hid/hid_backend.h"
#include "devices/replay/raw_log.h"
#include "devices/spsc_ring.h"
#include "devices/vive/vive_config.h"
#include "devices/vive/vive_imu.h"

namespace vrg {

struct ViveImuDeviceOptions {
  size_t ring_slots = 4096;   // ~4 s of a 1 kHz IMU (the kernel's hidraw queue holds 64 reports)
  int read_timeout_ms = 100;  // the reader sees the stop flag this often
  // Raw capture (devices/replay/raw_log.h): every feature reply and input report, as it arrives,
  // under stream id `raw_stream`. The log must outlive the device.
  RawLogWriter* raw_log = nullptr;
  uint16_t raw_stream = 0;
  // false: no reader thread; Poll() reads the device itself (Read(0) until it has nothing), so
  // what a Poll sees depends only on the device (deterministic for a replay paced by its caller,
  // RawLogHidBackend::SetGate). Live devices want the thread (the kernel's queue is short).
  bool reader_thread = true;
};

struct ViveImuReading {
  int64_t device_ns = 0;         // unwrapped device clock
  int64_t host_ns = 0;           // host monotonic time the report was read
  Vec3d accel_mps2, gyro_radps;  // calibrated, in the IMU's own axes
};

// What a stream of readings says about the device: the nominal rate (1 / median spacing of the
// device clock) and the median |acc| over the quieter half of the samples (by |gyro|: at rest).
struct ImuStreamStats {
  double sample_rate_hz = 0;
  double accel_rest_mps2_median = 0;
};
ImuStreamStats SummarizeImuReadings(const std::vector<ViveImuReading>& readings);

// The IMU interfaces of the Vive-family devices a backend lists (interface 0 of the lighthouse
// receivers 28de:2000 / 28de:2300 / 28de:2101, as the drivers open them).
StatusOr<std::vector<HidDeviceInfo>> FindViveImuInterfaces(HidBackend* backend);

// Per-model axis fix-ups (from Monado's and OpenHMD's Vive drivers;
// unverified on our hardware): the sign to apply to each IMU axis to get the device's own frame
// (OpenXR convention for a headset: +x right, +y up, +z back). The original Vive (28de:2000,
// model "Vive MV"...) negates y and z; the Vive Pro (28de:2300 with a "Vive Pro" model that is
// not a tracker) negates x and z; anything else is left as is (`known` false).
struct ImuAxisSigns {
  Vec3d sign{1, 1, 1};
  bool known = false;
  std::string model;  // what the rule matched: "Vive", "Vive Pro", or "" (unknown)
};
ImuAxisSigns ImuAxisSignsFor(uint16_t product_id, const ViveConfig& config);

class ViveImuDevice {
 public:
  static StatusOr<std::unique_ptr<ViveImuDevice>> Open(HidBackend* backend,
                                                       const HidDeviceInfo& info,
                                                       const ViveImuDeviceOptions& options = {});
  ~ViveImuDevice();  // stops and joins the reader, then closes the device
  ViveImuDevice(const ViveImuDevice&) = delete;
  ViveImuDevice& operator=(const ViveImuDevice&) = delete;

  const ViveConfig& config() const { return config_; }
  const std::string& config_json() const { return config_json_; }
  const std::string& config_compressed() const { return config_compressed_; }
  double accel_range_g() const { return accel_range_g_; }
  double gyro_range_dps() const { return gyro_range_dps_; }
  // "feature_0x01" or "default" (the device did not answer 0x01: ±4 g, ±500 °/s assumed).
  const std::string& range_source() const { return range_source_; }

  // Consumer side: decodes every waiting report; appends the new samples, oldest first.
  Status Poll(std::vector<ViveImuReading>* out);
  bool lost() const { return lost_.load(); }  // the device went away (read error)
  std::string lost_reason() const;
  int64_t reports() const { return reports_; }              // IMU reports decoded so far
  int64_t other_reports() const { return other_reports_; }  // other ids or sizes, skipped
  int64_t lost_samples() const { return decoder_.lost_samples(); }
  int64_t ring_overflow() const { return static_cast<int64_t>(ring_.overflow()); }

 private:
  struct RawReport {
    int64_t host_ns = 0;
    uint8_t length = 0;
    std::array<char, 64> bytes{};
  };
  ViveImuDevice(std::unique_ptr<HidDevice> device, const ViveImuDeviceOptions& o)
      : device_(std::move(device)), options_(o), ring_(o.ring_slots) {}
  Status Init();
  StatusOr<std::string> GetFeature(uint8_t id);  // logged to the raw log
  void Run();
  // One Read(): true with a report in *raw; false on a timeout, or a loss (lost() is then set).
  bool ReadOnce(int timeout_ms, RawReport* raw);
  Status Decode(const RawReport& raw, std::vector<ViveImuReading>* out);

  std::unique_ptr<HidDevice> device_;
  ViveImuDeviceOptions options_;
  SpscRing<RawReport> ring_;
  std::thread reader_;
  std::atomic<bool> stop_{false}, lost_{false};
  std::string lost_reason_;  // written by the reader before lost_ is set
  ViveConfig config_;
  std::string config_json_, config_compressed_;
  double accel_range_g_ = 4, gyro_range_dps_ = 500;
  std::string range_source_ = "default";
  ViveImuDecoder decoder_;
  std::vector<ViveImuSample> scratch_;
  int64_t reports_ = 0, other_reports_ = 0;
};

}  // namespace vrg
