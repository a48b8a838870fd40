// Runs the Vive IMU driver on every Vive-family IMU interface of a HID backend for a while (a live
// capture, or a usbmon capture or raw log served as devices) and summarises each device's stream.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "devices/hid/hid_backend.h"

namespace vrg {

struct ImuDriverRunOptions {
  double seconds = 10;  // until each device is lost or this much wall time has passed
  std::string raw_out;  // a raw log (.vrgraw) of the traffic; "" = none
  // Stop 1 s after the last data (a replayed capture ends; live devices keep streaming).
  bool stop_when_idle = false;
};

// Per device: path, model and serial, configuration size, accelerometer range and its source,
// reports, samples, rate, sequence gaps, ring overflow, |acc| at rest (median of the quieter half
// by gyro) and why it was lost ("" = not lost), as a JSON array.
StatusOr<nlohmann::json> RunViveImuDrivers(HidBackend* backend, const ImuDriverRunOptions& options);

}  // namespace vrg
