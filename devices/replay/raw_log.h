// Raw device traffic as it arrived, before parsing, in an append-only side file (.vrgraw), so a
// session's device input can be replayed bit for bit through the same drivers and parsers
// (what the device sent, before parsing, as rr-style record/replay tools keep it). Format,
// little-endian:
//   "VRGRAW01" (8 bytes), u32 header length, header JSON (devices: stream id, path, VID/PID,
//   interface, serial; software), then records:
//   u32 payload length, u8 kind, u16 stream, i64 host_monotonic_ns, payload, u32 CRC-32 of
//   everything in the record before it.
// A killed writer leaves a readable file. The reader skips a damaged record by resynchronising on
// the next intact one (length plausible, CRC right), reports each damaged byte range, and stops at
// an incomplete last record, saying where.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace vrg {

enum class RawKind : uint8_t {
  kInputReport = 1,     // an input report as hidapi returned it (report id first)
  kFeatureReply = 2,    // a feature report reply (id first)
  kDeviceLost = 3,      // payload: the reason
  kBridgeDatagram = 4,  // a pose-bridge UDP datagram as received (schemas/BRIDGE.md)
};

struct RawRecord {
  RawKind kind = RawKind::kInputReport;
  uint16_t stream = 0;
  int64_t host_ns = 0;
  std::string bytes;
  uint64_t offset = 0;  // where the record starts in its file (set by the reader)
};

// Thread-safe (one mutex): every device's reader thread may append.
class RawLogWriter {
 public:
  static StatusOr<std::unique_ptr<RawLogWriter>> Create(const std::string& path,
                                                        const std::string& header_json);
  ~RawLogWriter();
  Status Append(const RawRecord& record);
  Status Close();  // flushes; further appends fail
  int64_t records() const;

 private:
  RawLogWriter(FILE* f, std::string path) : f_(f), path_(std::move(path)) {}
  mutable std::mutex mutex_;
  FILE* f_;
  std::string path_;
  std::string buffer_;
  int64_t records_ = 0;
  Status error_;
};

struct RawLog {
  std::string header_json;
  std::vector<RawRecord> records;
  // Empty when the file ends on a whole record; else why reading stopped ("byte N: ...").
  std::string truncated;
  // Byte ranges [begin, end) skipped as damaged, each followed by an intact record.
  std::vector<std::pair<uint64_t, uint64_t>> damaged;
  // "bytes A-B damaged, ..., stopped at byte N: ..."; "" for an intact file.
  std::string DamageSummary() const;
  // Records per stream and kind: [{"stream": id, "input_reports": n, "feature_replies": n,
  // "device_lost": n, "bridge_datagrams": n, "other": n}, ...], each kind only when present (a
  // headset's lightcap interface, say, is logged but never parsed).
  nlohmann::json StreamsJson() const;
};

StatusOr<RawLog> ReadRawLog(const std::string& path);
// The same over a file's bytes in memory; `path` only names it in errors.
StatusOr<RawLog> ParseRawLog(const std::string& bytes, const std::string& path);

}  // namespace vrg
