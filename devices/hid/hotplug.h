// USB arrival and removal notifications (libusb's hotplug API), so that a device that was unplugged
// mid-session can be reopened when it comes back. The monitor's thread only pushes events into an
// SPSC ring; the VR loop drains it without blocking. FakeHotplugMonitor injects events in tests.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/status.h"

namespace vrg {

struct HotplugEvent {
  bool arrived = false;  // false: removed
  uint16_t vendor_id = 0, product_id = 0;
  int bus = 0, address = 0;
  int64_t host_ns = 0;
};

class HotplugMonitor {
 public:
  virtual ~HotplugMonitor() = default;
  // Appends the events that arrived since the last call; never blocks.
  virtual void Drain(std::vector<HotplugEvent>* out) = 0;
};

// libusb 1.0 hotplug callbacks for one vendor (0x28de: Valve's lighthouse devices), handled on the
// monitor's own thread. Fails when libusb lacks hotplug support on this system.
StatusOr<std::unique_ptr<HotplugMonitor>> StartLibusbHotplug(uint16_t vendor_id);

class FakeHotplugMonitor final : public HotplugMonitor {
 public:
  void Inject(const HotplugEvent& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(e);
  }
  void Drain(std::vector<HotplugEvent>* out) override {
    std::lock_guard<std::mutex> lock(mutex_);
    out->insert(out->end(), pending_.begin(), pending_.end());
    pending_.clear();
  }

 private:
  std::mutex mutex_;
  std::vector<HotplugEvent> pending_;
};

}  // namespace vrg
