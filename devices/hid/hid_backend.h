// The thin layer between the drivers and HID devices (as in Monado's os/os_hid.h):
// enumerate, open by path, read input reports with a timeout, get feature reports. Implemented on
// hidapi's hidraw backend (hid_backend_hidapi.cc) and, for tests and replay, on a capture
// (fake_hid.h). Drivers see only this interface, so every driver path runs without hardware.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

struct HidDeviceInfo {
  std::string path;  // backend-specific (hidraw node, or "capture:BUS:DEV:EP")
  uint16_t vendor_id = 0, product_id = 0;
  int interface_number = -1;
  std::string serial, manufacturer, product;
};

class HidDevice {
 public:
  virtual ~HidDevice() = default;
  // One input report (report id first), "" on timeout; an error means the device is gone.
  // Called only from the device's reader thread.
  virtual StatusOr<std::string> Read(int timeout_ms) = 0;
  // Feature report `report_id` (id first, at most `max_bytes`). Call before the reader starts.
  virtual StatusOr<std::string> GetFeature(uint8_t report_id, size_t max_bytes) = 0;
};

class HidBackend {
 public:
  virtual ~HidBackend() = default;
  virtual std::string name() const = 0;
  // Devices matching vendor (and product when non-zero).
  virtual StatusOr<std::vector<HidDeviceInfo>> Enumerate(uint16_t vendor_id,
                                                         uint16_t product_id) = 0;
  virtual StatusOr<std::unique_ptr<HidDevice>> Open(const std::string& path) = 0;
};

// hidapi 0.13 (hidraw backend): the kernel's hid-generic stays bound, so SteamVR may keep running.
// An EACCES on open says to install the udev rules (scripts/install-udev-rules).
std::unique_ptr<HidBackend> MakeHidapiBackend();

}  // namespace vrg
