#include "devices/hid/raw_hid_logger.h"

#include "core/time.h"

namespace vrg {

StatusOr<std::unique_ptr<RawHidLogger>> RawHidLogger::Open(HidBackend* backend,
                                                           const HidDeviceInfo& info,
                                                           RawLogWriter* log, uint16_t stream,
                                                           int read_timeout_ms) {
  if (log == nullptr) return Status::InvalidArgument("RawHidLogger: no raw log to write to");
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<HidDevice> device, backend->Open(info.path));
  std::unique_ptr<RawHidLogger> l(
      new RawHidLogger(std::move(device), log, stream, read_timeout_ms));
  l->reader_ = std::thread([p = l.get()] { p->Run(); });
  return l;
}

RawHidLogger::~RawHidLogger() {
  stop_.store(true);
  if (reader_.joinable()) reader_.join();
}

void RawHidLogger::Run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    StatusOr<std::string> r = device_->Read(timeout_ms_);
    if (!r.ok()) {
      lost_reason_ = r.status().message();
      if (!log_->Append({RawKind::kDeviceLost, stream_, MonotonicNowNs(), lost_reason_}).ok()) {
        append_errors_.fetch_add(1);
      }
      lost_.store(true);
      return;
    }
    if (r->empty()) continue;
    // A failed append (disk full) must not stop the reader; the writer keeps the error.
    if (!log_->Append({RawKind::kInputReport, stream_, MonotonicNowNs(), *r}).ok()) {
      append_errors_.fetch_add(1, std::memory_order_relaxed);
    }
    reports_.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace vrg
