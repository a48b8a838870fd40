// Linux usbmon captures (pcap, link type 220 LINUX_USB_MMAPPED or 189 LINUX_USB; optionally
// gzip-compressed) as a stream of USB transfer completions: the importer that turns public
// captures into replayable raw-report streams. Pure parsing over bytes; errors name the file and
// the byte offset.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

struct UsbPacket {
  int64_t time_ns = 0;   // capture timestamp (host clock)
  char event = 0;        // 'S' submit, 'C' complete, 'E' error
  uint8_t transfer = 0;  // 0 isochronous, 1 interrupt, 2 control, 3 bulk
  uint8_t endpoint = 0;  // with 0x80 for IN
  uint8_t device = 0;
  uint16_t bus = 0;
  int32_t status = 0;
  std::string data;  // the captured payload
};

struct UsbCapture {
  uint32_t link_type = 0;
  std::vector<UsbPacket> packets;
  // Where a capture cut off mid-record ends ("byte N: <what>"); "" when it ends on a record
  // boundary. The packets before it are kept.
  std::string truncated;
};

// Reads FILE (.pcap or .pcap.gz, decompressed with zlib). A capture cut off mid-record (a killed
// tcpdump) keeps every whole record and says where it ends (UsbCapture::truncated).
StatusOr<UsbCapture> ReadUsbmonPcap(const std::string& path);
// Parses pcap bytes already in memory; `name` is used in errors.
StatusOr<UsbCapture> ParseUsbmonPcap(const std::string& bytes, const std::string& name);

// Interrupt-IN completions of one device and endpoint: the input reports a HID reader would see.
std::vector<const UsbPacket*> InterruptIn(const UsbCapture& c, uint16_t bus, uint8_t device,
                                          uint8_t endpoint);

}  // namespace vrg
