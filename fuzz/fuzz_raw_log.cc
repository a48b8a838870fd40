// libFuzzer target: the raw device log reader (devices/replay/raw_log.h) on bytes in memory, then
// the parsers its records feed on replay: bridge datagrams and Vive IMU input reports.
#include <cstdint>
#include <string>

#include "devices/bridge/bridge_protocol.h"
#include "devices/replay/raw_log.h"
#include "devices/vive/vive_imu.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  vrg::StatusOr<vrg::RawLog> log = vrg::ParseRawLog(bytes, "fuzz.vrgraw");
  if (!log.ok()) return 0;
  for (const vrg::RawRecord& r : log->records) {
    const auto* p = reinterpret_cast<const uint8_t*>(r.bytes.data());
    if (r.kind == vrg::RawKind::kBridgeDatagram) (void)vrg::ParseBridgePacket(p, r.bytes.size());
    if (r.kind == vrg::RawKind::kInputReport) (void)vrg::ParseViveImuReport(r.bytes);
  }
  return 0;
}
