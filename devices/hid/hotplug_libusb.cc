#include <libusb.h>

#include <atomic>
#include <thread>

#include "core/time.h"
#include "devices/hid/hotplug.h"
#include "devices/spsc_ring.h"

namespace vrg {
namespace {

class LibusbHotplugMonitor final : public HotplugMonitor {
 public:
  LibusbHotplugMonitor() : ring_(256) {}
  ~LibusbHotplugMonitor() override {
    stop_.store(true);
    if (ctx_ != nullptr && registered_) libusb_hotplug_deregister_callback(ctx_, handle_);
    if (thread_.joinable()) thread_.join();
    if (ctx_ != nullptr) libusb_exit(ctx_);
  }

  Status Start(uint16_t vendor_id) {
    if (libusb_init(&ctx_) != 0) return Status::IoError("libusb: init failed");
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
      return Status::IoError("libusb: no hotplug support on this system");
    }
    const int rc = libusb_hotplug_register_callback(
        ctx_,
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                                          LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        LIBUSB_HOTPLUG_NO_FLAGS, vendor_id, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        &LibusbHotplugMonitor::Callback, this, &handle_);
    if (rc != LIBUSB_SUCCESS) {
      return Status::IoError(std::string("libusb: hotplug registration failed: ") +
                             libusb_error_name(rc));
    }
    registered_ = true;
    thread_ = std::thread([this] {
      while (!stop_.load(std::memory_order_relaxed)) {
        timeval tv{0, 100000};  // sees stop_ every 100 ms
        libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
      }
    });
    return Status::Ok();
  }

  void Drain(std::vector<HotplugEvent>* out) override {
    HotplugEvent e;
    while (ring_.TryPop(&e)) out->push_back(e);
  }

 private:
  static int LIBUSB_CALL Callback(libusb_context*, libusb_device* device,
                                  libusb_hotplug_event event, void* self) {
    auto* m = static_cast<LibusbHotplugMonitor*>(self);
    HotplugEvent e;
    e.arrived = event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED;
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(device, &d) == 0) {
      e.vendor_id = d.idVendor;
      e.product_id = d.idProduct;
    }
    e.bus = libusb_get_bus_number(device);
    e.address = libusb_get_device_address(device);
    e.host_ns = MonotonicNowNs();
    m->ring_.TryPush(e);  // full: dropped (the reopen also retries on a timer)
    return 0;             // stay registered
  }

  libusb_context* ctx_ = nullptr;
  libusb_hotplug_callback_handle handle_ = 0;
  bool registered_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  SpscRing<HotplugEvent> ring_;
};

}  // namespace

StatusOr<std::unique_ptr<HotplugMonitor>> StartLibusbHotplug(uint16_t vendor_id) {
  auto m = std::make_unique<LibusbHotplugMonitor>();
  VRG_RETURN_IF_ERROR(m->Start(vendor_id));
  return std::unique_ptr<HotplugMonitor>(std::move(m));
}

}  // namespace vrg
