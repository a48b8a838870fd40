#include "devices/vive/imu_headset_source.h"

#include <algorithm>
#include <cmath>

namespace vrg {

StatusOr<std::unique_ptr<ViveImuDevice>> ReopenViveHeadset(HidBackend* backend,
                                                           const HidDeviceInfo& imu,
                                                           const ViveImuDeviceOptions& io,
                                                           std::unique_ptr<RawHidLogger>* lightcap,
                                                           uint16_t lightcap_stream) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> now, FindViveImuInterfaces(backend));
  for (const HidDeviceInfo& d : now) {
    if (d.product_id != imu.product_id || d.serial != imu.serial) continue;
    VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViveImuDevice> device,
                         ViveImuDevice::Open(backend, d, io));
    if (lightcap != nullptr && io.raw_log != nullptr && (!*lightcap || (*lightcap)->lost())) {
      StatusOr<std::vector<HidDeviceInfo>> same = backend->Enumerate(d.vendor_id, d.product_id);
      for (const HidDeviceInfo& l : same.ok() ? *same : std::vector<HidDeviceInfo>{}) {
        if (l.interface_number != 1 || l.serial != d.serial) continue;
        lightcap->reset();  // the lost logger's reader has stopped; release its handle first
        StatusOr<std::unique_ptr<RawHidLogger>> logger =
            RawHidLogger::Open(backend, l, io.raw_log, lightcap_stream);
        if (logger.ok()) *lightcap = std::move(*logger);
        break;
      }
    }
    return device;
  }
  return Status::NotFound("not back yet");
}

ImuHeadsetSource::ImuHeadsetSource(std::unique_ptr<HandSource> inner,
                                   std::unique_ptr<ViveImuDevice> imu, uint16_t product_id,
                                   const Vec3d& eye_m, const Vec3d& forward, Reopen reopen,
                                   HotplugMonitor* hotplug, double retry_s)
    : inner_(std::move(inner)),
      imu_(std::move(imu)),
      axes_(ImuAxisSignsFor(product_id, imu_->config())),
      name_("vive:" +
            (imu_->config().serial.empty() ? std::string("unknown") : imu_->config().serial)),
      eye_m_(eye_m),
      forward_(forward),
      reopen_(std::move(reopen)),
      hotplug_(hotplug),
      retry_ns_(static_cast<int64_t>(retry_s * 1e9)) {
  readings_.reserve(4096);
}

ImuHeadsetSource::~ImuHeadsetSource() {
  if (reopen_thread_.joinable()) reopen_thread_.join();
}

std::string ImuHeadsetSource::description() const { return name_ + "+" + inner_->description(); }

void ImuHeadsetSource::StartReopen() {
  if (reopen_thread_.joinable()) reopen_thread_.join();
  reopen_done_.store(false);
  reopen_thread_ = std::thread([this] {
    reopened_ = reopen_();
    reopen_done_.store(true);
  });
}

void ImuHeadsetSource::Poll(int64_t now_ns) {
  inner_->Poll(now_ns);  // the IMU's orientation is always the newest
  hotplug_events_.clear();
  if (hotplug_ != nullptr) hotplug_->Drain(&hotplug_events_);
  if (imu_->lost()) {
    if (!lost_reported_) {
      lost_reported_ = true;
      notices_.push_back({true, name_, imu_->lost_reason(), now_ns});
      next_retry_ns_ = now_ns + retry_ns_;
    }
    // A reopen that finished: swap the device in and start the filter over (a new device clock).
    if (reopen_thread_.joinable() && reopen_done_.load()) {
      reopen_thread_.join();
      if (reopened_.ok() && *reopened_) {
        lost_samples_before_ += imu_->lost_samples();
        overflow_before_ += imu_->ring_overflow();
        imu_ = std::move(*reopened_);
        last_device_ns_ = -1;
        last_overflow_ = 0;
        filter_ = OrientationFilter();
        aligned_ = false;
        lost_reported_ = false;
        ++reconnects_;
        notices_.push_back({false, name_, "", now_ns});
      }
      reopened_ = std::unique_ptr<ViveImuDevice>();
    }
    const bool arrived =
        std::any_of(hotplug_events_.begin(), hotplug_events_.end(),
                    [](const HotplugEvent& e) { return e.arrived && e.vendor_id == 0x28de; });
    if (reopen_ && imu_->lost() && !reopen_thread_.joinable() &&
        (arrived || now_ns >= next_retry_ns_)) {
      next_retry_ns_ = now_ns + retry_ns_;
      StartReopen();
    }
  }
  readings_.clear();
  if (imu_->Poll(&readings_).ok()) {
    const uint64_t overflow = static_cast<uint64_t>(imu_->ring_overflow());
    for (const ViveImuReading& r : readings_) {
      if (last_device_ns_ >= 0 && r.device_ns - last_device_ns_ > kImuGapNs) {
        DeviceNotice n;
        n.lost = false;
        n.device = name_;
        n.detail = overflow > last_overflow_ ? "reports dropped (ring overflow)" : "samples lost";
        n.time_ns = now_ns;
        n.gap_ns = r.device_ns - last_device_ns_;
        notices_.push_back(n);
        ++gaps_;
      }
      last_device_ns_ = std::max(last_device_ns_, r.device_ns);
      const Vec3d& s = axes_.sign;
      filter_.Update(r.device_ns,
                     {r.gyro_radps.x * s.x, r.gyro_radps.y * s.y, r.gyro_radps.z * s.z},
                     {r.accel_mps2.x * s.x, r.accel_mps2.y * s.y, r.accel_mps2.z * s.z});
    }
    samples_ += static_cast<int64_t>(readings_.size());
    last_overflow_ = overflow;
  }
  if (filter_.initialized() && !aligned_) {
    // Turn about +y so that the head's -z, projected on the floor, points along `forward`.
    const Vec3d look = filter_.world_from_imu().Rotate({0, 0, -1});
    const double have = std::atan2(-look.x, -look.z), want = std::atan2(-forward_.x, -forward_.z);
    world_from_filter_ = Quatd::FromAxisAngle({0, 1, 0}, want - have);
    aligned_ = true;
  }
}

HeadsetPose ImuHeadsetSource::headset() const {
  const HeadsetPose from_inner = inner_->headset();
  if (from_inner.valid || !aligned_ || imu_->lost()) return from_inner;
  HeadsetPose h;
  h.valid = true;
  h.world_from_head.rotation = world_from_filter_ * filter_.world_from_imu();
  h.world_from_head.translation = eye_m_;
  return h;
}

nlohmann::json ImuHeadsetSource::StatsJson() const {
  nlohmann::json j = inner_->StatsJson();
  if (j.is_null()) j = nlohmann::json::object();
  j["imu"] = {{"device", name_},
              {"samples", samples_},
              {"lost_samples", lost_samples_before_ + imu_->lost_samples()},
              {"ring_overflow", overflow_before_ + imu_->ring_overflow()},
              {"gaps", gaps_},
              {"reconnects", reconnects_}};
  return j;
}

std::vector<DeviceNotice> ImuHeadsetSource::TakeDeviceNotices() {
  std::vector<DeviceNotice> out = inner_->TakeDeviceNotices();
  out.insert(out.end(), notices_.begin(), notices_.end());
  notices_.clear();
  return out;
}

}  // namespace vrg
