// Logs every input report of one HID interface to a raw device log (devices/replay/raw_log.h) on
// its own reader thread, without parsing. For the lightcap interfaces of Vive-family devices
// (interface 1: report 0x25 on the original Vive's EP 0x82 in the public capture; 0x28 "raw mode 1"
// on the wired gen-2 tracker): lighthouse 6-DoF solving is out of scope, so their pulses are kept
// for offline processing (the light-sensor reports Monado's and OpenHMD's Vive drivers parse).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "devices/hid/hid_backend.h"
#include "devices/replay/raw_log.h"

namespace vrg {

class RawHidLogger {
 public:
  // `log` must outlive the logger; reports go under stream id `stream`.
  static StatusOr<std::unique_ptr<RawHidLogger>> Open(HidBackend* backend,
                                                      const HidDeviceInfo& info, RawLogWriter* log,
                                                      uint16_t stream, int read_timeout_ms = 100);
  ~RawHidLogger();  // stops and joins the reader
  RawHidLogger(const RawHidLogger&) = delete;
  RawHidLogger& operator=(const RawHidLogger&) = delete;

  int64_t reports() const { return reports_.load(); }
  int64_t append_errors() const { return append_errors_.load(); }
  bool lost() const { return lost_.load(); }  // the device went away (read error; logged)
  std::string lost_reason() const { return lost_.load() ? lost_reason_ : ""; }

 private:
  RawHidLogger(std::unique_ptr<HidDevice> device, RawLogWriter* log, uint16_t stream, int timeout)
      : device_(std::move(device)), log_(log), stream_(stream), timeout_ms_(timeout) {}
  void Run();

  std::unique_ptr<HidDevice> device_;
  RawLogWriter* log_;
  uint16_t stream_;
  int timeout_ms_;
  std::thread reader_;
  std::atomic<bool> stop_{false}, lost_{false};
  std::atomic<int64_t> reports_{0}, append_errors_{0};
  std::string lost_reason_;  // written by the reader before lost_ is set
};

}  // namespace vrg
