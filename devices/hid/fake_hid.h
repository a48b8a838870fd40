// A HidBackend that serves a usbmon capture (devices/hid/usbmon_pcap.h) as devices: each (bus,
// device, interrupt-IN endpoint) with input reports is one device, whose Read() returns the
// captured reports in order and whose GetFeature() answers from the captured feature-report
// replies of that USB device, in order per report id. Replays a real device's traffic through a
// driver, and injects faults (an unplug after N reports) for tests.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <mutex>

#include "devices/hid/hid_backend.h"
#include "devices/hid/usbmon_pcap.h"
#include "devices/replay/raw_log.h"

namespace vrg {

struct CaptureDeviceId {
  uint16_t vendor_id = 0, product_id = 0;
  uint16_t bus = 0;
  uint8_t device = 0;
};

class CaptureHidBackend final : public HidBackend {
 public:
  // `ids` give the VID:PID of the capture's devices (from the capture's .usbdevs file, see
  // ReadUsbdevs); devices without an id are listed as 0000:0000.
  CaptureHidBackend(UsbCapture capture, std::vector<CaptureDeviceId> ids);
  std::string name() const override { return "capture"; }
  StatusOr<std::vector<HidDeviceInfo>> Enumerate(uint16_t vendor_id, uint16_t product_id) override;
  StatusOr<std::unique_ptr<HidDevice>> Open(const std::string& path) override;

  // Fault injection: the device at `path` fails every Read after `reports` reports (an unplug).
  void UnplugAfter(const std::string& path, int64_t reports);
  // The device comes back healthy: devices opened from now on read on (a reconnect).
  void Replug(const std::string& path);
  // Every GetFeature request made so far, as "path:0xID", in order (init sequences are data).
  std::vector<std::string> feature_requests() const;

 private:
  friend class CaptureHidDevice;
  UsbCapture capture_;
  std::vector<CaptureDeviceId> ids_;
  std::map<std::string, int64_t> unplug_after_;
  mutable std::mutex mutex_;
  std::vector<std::string> feature_requests_;
};

// A HidBackend serving a raw device log (devices/replay/raw_log.h): each stream of the log's header
// is a device ("raw:STREAM") whose Read() returns its input reports and GetFeature() its feature
// replies, in the order they were captured, up to its first recorded loss (then an error): a
// session's devices replayed through the drivers.
class RawLogHidBackend final : public HidBackend {
 public:
  static StatusOr<std::unique_ptr<RawLogHidBackend>> Load(const std::string& path);
  std::string name() const override { return "raw log"; }
  StatusOr<std::vector<HidDeviceInfo>> Enumerate(uint16_t vendor_id, uint16_t product_id) override;
  StatusOr<std::unique_ptr<HidDevice>> Open(const std::string& path) override;
  // With a gate, the devices opened after this call return from Read() only the reports logged at
  // or before gate() (the log's host clock), "" at once otherwise, and the recorded loss once its
  // time has come: a replay paced by its caller (a ViveImuDevice without a reader thread, polled
  // by a session replayed on a fake clock). Without one, Read() returns every report in order.
  void SetGate(std::function<int64_t()> gate) { gate_ = std::move(gate); }

 private:
  std::string path_;
  RawLog log_;
  std::function<int64_t()> gate_;
  std::vector<std::pair<uint16_t, HidDeviceInfo>> devices_;  // stream id, as captured
};

// The header JSON of a raw log: the HID devices as streams first_hid_stream + i, and, when
// `bridge_address` is not empty, the pose bridge as stream 0 (kind "bridge", with the glove
// skeleton's `glove_scale` so that a replay composes gloves the same way); software version.
std::string RawLogHeaderJson(const std::vector<HidDeviceInfo>& devices,
                             uint16_t first_hid_stream = 0, const std::string& bridge_address = "",
                             double glove_scale = 1.0);

// A usbmon capture (and its FILE.usbdevs, for the devices' VID:PID, when present) as HID devices.
StatusOr<std::unique_ptr<CaptureHidBackend>> OpenCaptureHidBackend(const std::string& pcap_path);

// Parses a libsurvive-style .usbdevs file: lines "VID PID BUS DEV NAME" (decimal).
StatusOr<std::vector<CaptureDeviceId>> ReadUsbdevs(const std::string& path);

}  // namespace vrg
