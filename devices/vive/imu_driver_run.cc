#include "devices/vive/imu_driver_run.h"

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "core/time.h"
#include "devices/hid/fake_hid.h"
#include "devices/replay/raw_log.h"
#include "devices/vive/vive_device.h"

namespace vrg {

StatusOr<nlohmann::json> RunViveImuDrivers(HidBackend* backend, const ImuDriverRunOptions& run) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> imus, FindViveImuInterfaces(backend));
  if (imus.empty()) return Status::NotFound(backend->name() + ": no Vive IMU interfaces");
  std::unique_ptr<RawLogWriter> log;
  if (!run.raw_out.empty()) {
    VRG_ASSIGN_OR_RETURN(log, RawLogWriter::Create(run.raw_out, RawLogHeaderJson(imus)));
  }
  std::vector<std::unique_ptr<ViveImuDevice>> devices;
  for (size_t i = 0; i < imus.size(); ++i) {
    ViveImuDeviceOptions o;
    o.ring_slots = 1 << 16;
    o.raw_log = log.get();
    o.raw_stream = static_cast<uint16_t>(i);
    VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViveImuDevice> d,
                         ViveImuDevice::Open(backend, imus[i], o));
    devices.push_back(std::move(d));
  }
  std::vector<std::vector<ViveImuReading>> readings(devices.size());
  const int64_t end = MonotonicNowNs() + static_cast<int64_t>(run.seconds * 1e9);
  int64_t idle_since = MonotonicNowNs();
  while (MonotonicNowNs() < end) {
    bool any = false, all_lost = true;
    for (size_t i = 0; i < devices.size(); ++i) {
      const size_t before = readings[i].size();
      VRG_RETURN_IF_ERROR(devices[i]->Poll(&readings[i]));
      any |= readings[i].size() > before;
      all_lost &= devices[i]->lost();
    }
    if (all_lost) break;
    if (any) idle_since = MonotonicNowNs();
    // A replayed capture ends: stop after 1 s without data (live devices keep streaming).
    if (run.stop_when_idle && MonotonicNowNs() - idle_since > 1'000'000'000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < devices.size(); ++i) {
    VRG_RETURN_IF_ERROR(devices[i]->Poll(&readings[i]));
    const std::vector<ViveImuReading>& r = readings[i];
    const ImuStreamStats stats = SummarizeImuReadings(r);
    out.push_back({{"path", imus[i].path},
                   {"model_number", devices[i]->config().model_number},
                   {"serial", devices[i]->config().serial},
                   {"config_json_bytes", devices[i]->config_json().size()},
                   {"accel_range_g", devices[i]->accel_range_g()},
                   {"range_source", devices[i]->range_source()},
                   {"imu_reports", devices[i]->reports()},
                   {"imu_samples", r.size()},
                   {"sample_rate_hz", stats.sample_rate_hz},
                   {"sequence_gaps", devices[i]->lost_samples()},
                   {"ring_overflow", devices[i]->ring_overflow()},
                   {"accel_rest_mps2_median", stats.accel_rest_mps2_median},
                   {"lost", devices[i]->lost_reason()}});
  }
  devices.clear();  // readers joined before the log closes
  if (log) VRG_RETURN_IF_ERROR(log->Close());
  return out;
}

}  // namespace vrg
