// A Vive-family headset IMU as the headset of another source (3-DoF orientation, fixed eye).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "devices/hand_source.h"
#include "devices/hid/hotplug.h"
#include "devices/hid/raw_hid_logger.h"
#include "devices/vive/orientation_filter.h"
#include "devices/vive/vive_device.h"

namespace vrg {

// Reopens a Vive headset that came back: its IMU by product and serial (a replug may give it a new
// path) and, with `lightcap` set and `io.raw_log` given, a lightcap logger that was lost, on the
// same device's interface 1, into *lightcap (logging on `lightcap_stream` again). NotFound while
// the headset is not back. Meant for ImuHeadsetSource's reopen thread: the caller must not touch
// *lightcap until that thread is joined (destroying the source joins it).
StatusOr<std::unique_ptr<ViveImuDevice>> ReopenViveHeadset(
    HidBackend* backend, const HidDeviceInfo& imu, const ViveImuDeviceOptions& io,
    std::unique_ptr<RawHidLogger>* lightcap = nullptr, uint16_t lightcap_stream = 2);

// The headset's orientation from a Vive-family IMU (3-DoF: devices/vive/vive_device.h, the
// per-model axis fix-ups and devices/vive/orientation_filter.h) with the hands from `inner` (the
// pose bridge). The position is fixed at `eye_m` (no lighthouse solving); yaw has no reference, so
// the first orientation is turned about +y to look along `forward` (the table). A valid 6-DoF
// headset from `inner` (a bridge stream announced as the headset) wins. When the IMU is lost
// (unplugged) the headset falls back to `inner`'s and a notice says so once. With `reopen`, a lost
// IMU is reopened on a background thread (never on the VR loop: the init sequence reads feature
// reports) when `hotplug` reports a Valve device arriving, or every `retry_s` without one; the
// filter then starts over (a new device clock) and a notice says it is back.
class ImuHeadsetSource : public HandSource {
 public:
  using Reopen = std::function<StatusOr<std::unique_ptr<ViveImuDevice>>()>;
  ImuHeadsetSource(std::unique_ptr<HandSource> inner, std::unique_ptr<ViveImuDevice> imu,
                   uint16_t product_id, const Vec3d& eye_m, const Vec3d& forward,
                   Reopen reopen = nullptr, HotplugMonitor* hotplug = nullptr,
                   double retry_s = 2.0);
  ~ImuHeadsetSource() override;
  void Poll(int64_t now_ns) override;
  const std::array<HandInput, 2>& hands() const override { return inner_->hands(); }
  int64_t last_data_ns() const override { return inner_->last_data_ns(); }
  std::string description() const override;
  HeadsetPose headset() const override;
  // Also a gap notice when consecutive IMU samples are more than `kImuGapNs` apart on the
  // device's clock (dropped reports, lost samples).
  std::vector<DeviceNotice> TakeDeviceNotices() override;
  nlohmann::json StatsJson() const override;
  static constexpr int64_t kImuGapNs = 10'000'000;
  int64_t imu_samples() const { return samples_; }
  int reconnects() const { return reconnects_; }
  const ImuAxisSigns& axes() const { return axes_; }

 private:
  void StartReopen();
  std::unique_ptr<HandSource> inner_;
  std::unique_ptr<ViveImuDevice> imu_;
  ImuAxisSigns axes_;
  std::string name_;  // "vive:SERIAL", fixed at the first open
  Vec3d eye_m_, forward_;
  OrientationFilter filter_;
  std::vector<ViveImuReading> readings_;
  bool aligned_ = false;
  Quatd world_from_filter_;  // the yaw alignment
  int64_t samples_ = 0;
  int64_t last_device_ns_ = -1;  // newest sample's device time (-1: none, or a new device)
  uint64_t last_overflow_ = 0;   // the device's ring_overflow at the last Poll
  int64_t gaps_ = 0, lost_samples_before_ = 0, overflow_before_ = 0;  // over reopened devices
  bool lost_reported_ = false;
  std::vector<DeviceNotice> notices_;
  // Reconnection.
  Reopen reopen_;
  HotplugMonitor* hotplug_;
  int64_t retry_ns_;
  int64_t next_retry_ns_ = -1;
  std::vector<HotplugEvent> hotplug_events_;
  std::thread reopen_thread_;
  std::atomic<bool> reopen_done_{false};
  StatusOr<std::unique_ptr<ViveImuDevice>> reopened_{nullptr};
  int reconnects_ = 0;
};

}  // namespace vrg
