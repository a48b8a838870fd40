// libFuzzer target: the pose bridge receiver's logic without the socket
// (devices/bridge/bridge_receiver.h) over a stream of datagrams: the datagram filter (parse,
// per-stream sequence window: duplicates, late packets, loss, restarts) and the per-stream
// sender-to-host clock map the recorder stamps samples with. Input: records of [u16 length][u16
// arrival step in us][length bytes]; a length with its top bit set means "seal it": the target
// writes a valid CRC-32 into the last 4 bytes, so that mutations of the header and payload get past
// the checksum to the sequence and clock logic. Checks that every datagram is counted exactly once,
// loss never goes negative, and a stamp is never later than its datagram's arrival.
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <vector>

#include "devices/bridge/bridge_receiver.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vrg::BridgeDatagramFilter filter;
  std::map<uint16_t, vrg::BridgeClockMap> clocks;
  int64_t arrival_ns = 1'000'000'000, offered = 0, late = 0;
  size_t at = 0;
  while (at + 4 <= size) {
    uint16_t length = 0, step_us = 0;
    std::memcpy(&length, data + at, 2);
    std::memcpy(&step_us, data + at + 2, 2);
    at += 4;
    const bool seal = (length & 0x8000) != 0;
    const size_t n = std::min<size_t>(length & 0x7fff, size - at);
    std::vector<uint8_t> datagram(data + at, data + at + n);
    if (seal && n >= 4) {
      const uint32_t crc = static_cast<uint32_t>(crc32(0L, datagram.data(), n - 4));
      std::memcpy(datagram.data() + n - 4, &crc, 4);  // little-endian, as the protocol
    }
    arrival_ns += int64_t{step_us} * 1000;
    const int64_t reordered_before = filter.stats().reordered;
    const int64_t duplicates_before = filter.stats().duplicates;
    const int64_t garbage_before = filter.stats().garbage;
    const int64_t accepted_before = filter.stats().accepted;
    const std::optional<vrg::BridgePacket> p = filter.Accept(datagram.data(), n);
    at += n;
    ++offered;
    const vrg::BridgeStats& s = filter.stats();
    const int64_t counted = (s.accepted - accepted_before) + (s.garbage - garbage_before) +
                            (s.duplicates - duplicates_before);
    if (counted == 0) {
      if (s.reordered != reordered_before + 1) std::abort();  // dropped as late
      ++late;
    } else if (counted != 1) {
      std::abort();
    }
    if (s.lost < 0 || s.datagrams != offered) std::abort();
    if (!p) continue;
    vrg::BridgeClockMap& clock = clocks[p->stream];
    clock.Observe(p->sender_time_ns, arrival_ns);
    if (clock.ToHost(p->sender_time_ns) > arrival_ns) std::abort();
  }
  const vrg::BridgeStats& s = filter.stats();
  if (s.accepted + s.garbage + s.duplicates + late != s.datagrams) std::abort();
  return 0;
}
