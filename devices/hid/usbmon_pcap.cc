#include "devices/hid/usbmon_pcap.h"

#include <zlib.h>

#include <cstring>

#include "core/byte_cursor.h"

namespace vrg {
StatusOr<UsbCapture> ParseUsbmonPcap(const std::string& b, const std::string& name) {
  if (b.size() < 24)
    return Status::AtOffset(StatusCode::kDataLoss, name, 0, "too short for a pcap header");
  const uint32_t magic = LoadLittle<uint32_t>(b.data());
  bool nano = false;
  if (magic == 0xa1b23c4d)
    nano = true;
  else if (magic != 0xa1b2c3d4)
    return Status::AtOffset(StatusCode::kDataLoss, name, 0,
                            "not a little-endian pcap file (magic)");
  UsbCapture c;
  c.link_type = LoadLittle<uint32_t>(b.data() + 20);
  size_t header = 0;
  if (c.link_type == 220)
    header = 64;
  else if (c.link_type == 189)
    header = 48;
  else
    return Status::AtOffset(
        StatusCode::kDataLoss, name, 20,
        "link type " + std::to_string(c.link_type) + " is not usbmon (189 or 220)");
  size_t at = 24;
  while (at < b.size()) {
    if (b.size() - at < 16) {
      c.truncated = "byte " + std::to_string(at) + ": the capture ends inside a record header";
      break;
    }
    const uint32_t sec = LoadLittle<uint32_t>(b.data() + at),
                   frac = LoadLittle<uint32_t>(b.data() + at + 4);
    const uint32_t incl = LoadLittle<uint32_t>(b.data() + at + 8);
    if (incl > (1u << 24))
      return Status::AtOffset(StatusCode::kDataLoss, name, static_cast<int64_t>(at),
                              "record length " + std::to_string(incl) + " is not plausible");
    if (b.size() - at - 16 < incl) {
      c.truncated = "byte " + std::to_string(at) + ": the capture ends inside a record of " +
                    std::to_string(incl) + " bytes";
      break;
    }
    const size_t rec = at + 16;
    if (incl >= header) {
      UsbPacket p;
      p.time_ns = static_cast<int64_t>(sec) * 1'000'000'000LL +
                  static_cast<int64_t>(frac) * (nano ? 1 : 1000);
      p.event = static_cast<char>(b[rec + 8]);
      p.transfer = static_cast<uint8_t>(b[rec + 9]);
      p.endpoint = static_cast<uint8_t>(b[rec + 10]);
      p.device = static_cast<uint8_t>(b[rec + 11]);
      p.bus = LoadLittle<uint16_t>(b.data() + rec + 12);
      p.status = LoadLittle<int32_t>(b.data() + rec + 28);
      const uint32_t len_cap = LoadLittle<uint32_t>(b.data() + rec + 36);
      const size_t avail = incl - header;
      p.data = b.substr(rec + header, std::min<size_t>(len_cap, avail));
      c.packets.push_back(std::move(p));
    }
    at = rec + incl;
  }
  return c;
}

StatusOr<UsbCapture> ReadUsbmonPcap(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");  // reads plain files too
  if (!f) return Status::NotFound(path + ": cannot open");
  std::string bytes;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof(buf))) > 0) bytes.append(buf, static_cast<size_t>(n));
  const bool failed = n < 0;
  gzclose(f);
  if (failed) return Status::DataLoss(path + ": gzip stream is damaged");
  return ParseUsbmonPcap(bytes, path);
}

std::vector<const UsbPacket*> InterruptIn(const UsbCapture& c, uint16_t bus, uint8_t device,
                                          uint8_t endpoint) {
  std::vector<const UsbPacket*> out;
  for (const UsbPacket& p : c.packets) {
    if (p.event == 'C' && p.transfer == 1 && p.bus == bus && p.device == device &&
        p.endpoint == endpoint && p.status == 0 && !p.data.empty())
      out.push_back(&p);
  }
  return out;
}

}  // namespace vrg
