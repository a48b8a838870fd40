// libFuzzer target: the pose bridge's packet parser (devices/bridge/bridge_protocol.h). Any bytes
// must parse or be rejected without a crash, an out-of-bounds read or undefined behaviour; a packet
// that parses re-encodes to one that parses to the same header fields.
#include <cstdint>
#include <cstdlib>

#include "devices/bridge/bridge_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vrg::StatusOr<vrg::BridgePacket> p = vrg::ParseBridgePacket(data, size);
  if (!p.ok()) return 0;
  std::vector<uint8_t> again;
  vrg::EncodeBridgePacket(*p, &again);
  vrg::StatusOr<vrg::BridgePacket> q = vrg::ParseBridgePacket(again.data(), again.size());
  if (!q.ok() || q->type != p->type || q->stream != p->stream || q->sequence != p->sequence ||
      q->sender_time_ns != p->sender_time_ns) {
    std::abort();
  }
  return 0;
}
