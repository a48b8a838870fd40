#include "devices/replay/raw_log.h"

#include <zlib.h>

#include <cstring>
#include <map>

#include "core/byte_cursor.h"
#include "core/file_util.h"

namespace vrg {
namespace {

constexpr char kMagic[8] = {'V', 'R', 'G', 'R', 'A', 'W', '0', '1'};
constexpr size_t kRecordHead = 4 + 1 + 2 + 8;
constexpr uint32_t kMaxPayload = 1 << 16;

}  // namespace

StatusOr<std::unique_ptr<RawLogWriter>> RawLogWriter::Create(const std::string& path,
                                                             const std::string& header_json) {
  FILE* f = std::fopen(path.c_str(), "wbx");  // never overwrite
  if (!f) return Status::IoError(path + ": cannot create (exists, or the folder is missing)");
  std::string head(kMagic, sizeof(kMagic));
  AppendLittle<uint32_t>(&head, static_cast<uint32_t>(header_json.size()));
  head += header_json;
  if (std::fwrite(head.data(), 1, head.size(), f) != head.size() || std::fflush(f) != 0) {
    std::fclose(f);
    return Status::IoError(path + ": cannot write the header");
  }
  return std::unique_ptr<RawLogWriter>(new RawLogWriter(f, path));
}

RawLogWriter::~RawLogWriter() { (void)Close(); }

Status RawLogWriter::Append(const RawRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!f_) return Status::IoError(path_ + ": closed");
  if (r.bytes.size() > kMaxPayload) {
    return Status::InvalidArgument(path_ + ": a raw record of " + std::to_string(r.bytes.size()) +
                                   " bytes (at most 65536)");
  }
  const size_t start = buffer_.size();
  AppendLittle<uint32_t>(&buffer_, static_cast<uint32_t>(r.bytes.size()));
  AppendLittle<uint8_t>(&buffer_, static_cast<uint8_t>(r.kind));
  AppendLittle<uint16_t>(&buffer_, r.stream);
  AppendLittle<int64_t>(&buffer_, r.host_ns);
  buffer_ += r.bytes;
  AppendLittle<uint32_t>(&buffer_, static_cast<uint32_t>(crc32(
                                       0L, reinterpret_cast<const Bytef*>(buffer_.data() + start),
                                       static_cast<uInt>(buffer_.size() - start))));
  ++records_;
  // Whole records reach the kernel at least every 64 KiB (a killed process loses at most that).
  if (buffer_.size() >= 65536) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), f_) != buffer_.size() ||
        std::fflush(f_) != 0) {
      error_ = Status::IoError(path_ + ": write failed (disk full?)");
    }
    buffer_.clear();
  }
  return error_;
}

Status RawLogWriter::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!f_) return error_;
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), f_) != buffer_.size()) {
    error_ = Status::IoError(path_ + ": write failed (disk full?)");
  }
  if (std::fclose(f_) != 0 && error_.ok()) error_ = Status::IoError(path_ + ": close failed");
  f_ = nullptr;
  return error_;
}

int64_t RawLogWriter::records() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_;
}

namespace {

// The size of the whole, intact record starting at `at` (length plausible, inside the file, CRC
// right), or 0.
size_t WholeRecordAt(const std::string& s, size_t at) {
  if (at + kRecordHead + 4 > s.size()) return 0;
  const uint32_t n = LoadLittle<uint32_t>(s.data() + at);
  if (n > kMaxPayload || at + kRecordHead + n + 4 > s.size()) return 0;
  const uint32_t crc = LoadLittle<uint32_t>(s.data() + at + kRecordHead + n);
  const uint32_t want = static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(s.data() + at), static_cast<uInt>(kRecordHead + n)));
  return crc == want ? kRecordHead + n + 4 : 0;
}

std::string WhyNotARecord(const std::string& s, size_t at) {
  if (at + kRecordHead + 4 > s.size()) return "incomplete record";
  const uint32_t n = LoadLittle<uint32_t>(s.data() + at);
  if (n > kMaxPayload) return "record length " + std::to_string(n) + " too large";
  if (at + kRecordHead + n + 4 > s.size())
    return "record length " + std::to_string(n) + " runs past the end";
  return "record CRC mismatch";
}

}  // namespace

StatusOr<RawLog> ReadRawLog(const std::string& path) {
  StatusOr<std::string> file = ReadFileToString(path);
  if (!file.ok()) return file.status();
  return ParseRawLog(*file, path);
}

StatusOr<RawLog> ParseRawLog(const std::string& s, const std::string& path) {
  if (s.size() < 12 || std::memcmp(s.data(), kMagic, 8) != 0) {
    return Status::DataLoss(path + ": byte 0: not a raw device log (no \"VRGRAW01\")");
  }
  const uint32_t header = LoadLittle<uint32_t>(s.data() + 8);
  if (12 + static_cast<size_t>(header) > s.size()) {
    return Status::DataLoss(path + ": byte 8: header length " + std::to_string(header) +
                            " runs past the end");
  }
  RawLog log;
  log.header_json = s.substr(12, header);
  size_t at = 12 + header;
  while (at < s.size()) {
    const size_t n = WholeRecordAt(s, at);
    if (n > 0) {
      RawRecord r;
      r.kind = static_cast<RawKind>(LoadLittle<uint8_t>(s.data() + at + 4));
      r.stream = LoadLittle<uint16_t>(s.data() + at + 5);
      r.host_ns = LoadLittle<int64_t>(s.data() + at + 7);
      r.bytes = s.substr(at + kRecordHead, n - kRecordHead - 4);
      r.offset = at;
      log.records.push_back(std::move(r));
      at += n;
      continue;
    }
    // Damaged or cut: resynchronise on the next whole record (as the recording reader does).
    size_t next = at + 1;
    while (next < s.size() && WholeRecordAt(s, next) == 0) ++next;
    if (next >= s.size()) {
      log.truncated = "byte " + std::to_string(at) + ": " + WhyNotARecord(s, at);
      break;
    }
    log.damaged.push_back({at, next});
    at = next;
  }
  return log;
}

std::string RawLog::DamageSummary() const {
  std::string out;
  for (const auto& [begin, end] : damaged)
    out += (out.empty() ? "" : ", ") + std::string("bytes ") + std::to_string(begin) + "-" +
           std::to_string(end) + " damaged";
  if (!truncated.empty()) out += (out.empty() ? "" : ", ") + ("stopped at " + truncated);
  return out;
}

nlohmann::json RawLog::StreamsJson() const {
  std::map<uint16_t, std::map<std::string, int64_t>> streams;
  for (const RawRecord& rec : records) {
    const char* kind = rec.kind == RawKind::kInputReport      ? "input_reports"
                       : rec.kind == RawKind::kFeatureReply   ? "feature_replies"
                       : rec.kind == RawKind::kDeviceLost     ? "device_lost"
                       : rec.kind == RawKind::kBridgeDatagram ? "bridge_datagrams"
                                                              : "other";
    ++streams[rec.stream][kind];
  }
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [id, counts] : streams) {
    nlohmann::json j = counts;
    j["stream"] = id;
    out.push_back(j);
  }
  return out;
}

}  // namespace vrg
