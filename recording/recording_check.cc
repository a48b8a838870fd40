#include "recording/recording_check.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace vrg {
namespace {

constexpr uint32_t kHeaderType = static_cast<uint32_t>(RecordType::kHeader);
constexpr uint32_t kInputType = static_cast<uint32_t>(RecordType::kInput);
constexpr uint32_t kFrameType = static_cast<uint32_t>(RecordType::kFrame);
constexpr uint32_t kFooterType = static_cast<uint32_t>(RecordType::kFooter);

// Strips the "FILE: " prefix the decoders put in front of "byte N: ...".
std::string Problem(const Status& s, const std::string& path) {
  const std::string& m = s.message();
  return m.rfind(path + ": ", 0) == 0 ? m.substr(path.size() + 2) : m;
}

}  // namespace

StatusOr<CheckReport> CheckRecording(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordFile> file, RecordFile::Open(path));
  VRG_ASSIGN_OR_RETURN(const ScanResult scan, ScanRecording(*file));
  CheckReport r;
  r.problems = scan.problems;
  r.damaged_bytes = scan.damaged_bytes;
  auto problem = [&](uint64_t offset, const std::string& what) {
    r.problems.push_back({offset, what});
  };

  if (scan.records.empty() || scan.records[0].type != kHeaderType ||
      scan.records[0].offset != kPreambleSize) {
    problem(kPreambleSize, "the first record is not an intact header");
    return r;
  }
  RecordRef ref;
  VRG_ASSIGN_OR_RETURN(const std::string head, ReadRecordAt(*file, kPreambleSize, &ref));
  StatusOr<RecordingHeader> header = ParseHeaderPayload(head, path, kPreambleSize, nullptr);
  if (!header.ok()) {
    problem(kPreambleSize + kRecordHeaderSize, Problem(header.status(), path));
    return r;
  }
  const int64_t vertices = header->garment.vertex_count();
  int64_t last_index = -1, last_time = INT64_MIN, last_substep = -1;
  std::vector<uint64_t> frame_offsets;
  const std::string* footer_payload = nullptr;
  std::string footer;
  for (size_t k = 1; k < scan.records.size(); ++k) {
    const RecordRef& rec = scan.records[k];
    VRG_ASSIGN_OR_RETURN(const std::string payload, ReadRecordAt(*file, rec.offset, &ref));
    const uint64_t at = rec.offset + kRecordHeaderSize;
    if (footer_payload) problem(rec.offset, "record after the footer");
    if (rec.type == kHeaderType) {
      problem(rec.offset, "a second header record");
    } else if (rec.type == kInputType) {
      StatusOr<InputRecord> in = DecodeInput(payload, at);
      if (!in.ok()) {
        problem(rec.offset, Problem(in.status(), path));
        continue;
      }
      ++r.inputs;
      if (in->substep < last_substep)
        problem(rec.offset, "input substep " + std::to_string(in->substep) + " goes backwards");
      last_substep = in->substep;
    } else if (rec.type == kFrameType) {
      StatusOr<FrameRecord> f = DecodeFrame(payload, at, vertices);
      if (!f.ok()) {
        problem(rec.offset, Problem(f.status(), path));
        continue;
      }
      ++r.frames;
      frame_offsets.push_back(rec.offset);
      if (static_cast<int64_t>(f->index) <= last_index)
        problem(rec.offset, "frame index " + std::to_string(f->index) + " does not increase");
      if (f->time_ns < last_time)
        problem(rec.offset, "frame time_ns " + std::to_string(f->time_ns) + " goes backwards");
      nlohmann::json ev = nlohmann::json::parse(f->events_json, nullptr, false);
      if (ev.is_discarded() || !ev.is_array())
        problem(rec.offset, "frame " + std::to_string(f->index) + ": events are not a JSON array");
      last_index = f->index;
      last_time = f->time_ns;
    } else if (rec.type == kFooterType) {
      footer = payload;
      footer_payload = &footer;
      nlohmann::json fj = nlohmann::json::parse(payload, nullptr, false);
      if (fj.is_discarded() || !fj.is_object()) {
        problem(rec.offset, "footer is not a JSON object");
      } else if (!fj.contains("frame_offsets") || !fj["frame_offsets"].is_array() ||
                 !fj.contains("frames") || !fj["frames"].is_number_unsigned()) {
        problem(rec.offset, "footer lacks 'frames' or 'frame_offsets'");
      } else {
        std::vector<uint64_t> offsets;
        for (const auto& o : fj["frame_offsets"])
          offsets.push_back(o.is_number_unsigned() ? o.get<uint64_t>() : 0);
        if (offsets != frame_offsets || fj["frames"].get<uint64_t>() != frame_offsets.size())
          problem(rec.offset, "footer's frame index does not match the frame records");
      }
    }
  }
  r.complete = footer_payload && scan.trailer_ok;
  if (!r.complete) {
    problem(scan.file_size,
            "not closed cleanly (no footer/trailer): `vrgarment recording recover` salvages the "
            "intact frames");
  }
  return r;
}

StatusOr<RecoverReport> RecoverRecording(const std::string& in_path, const std::string& out_path) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordFile> file, RecordFile::Open(in_path));
  struct stat st_in, st_out;
  if (::stat(out_path.c_str(), &st_out) == 0) {
    if (::stat(in_path.c_str(), &st_in) == 0 && st_in.st_ino == st_out.st_ino)
      return Status::InvalidArgument(out_path + ": recover writes a new file, never the original");
    return Status::InvalidArgument(out_path + ": already exists (recover never overwrites)");
  }
  VRG_ASSIGN_OR_RETURN(const ScanResult scan, ScanRecording(*file));
  if (scan.records.empty() || scan.records[0].type != kHeaderType ||
      scan.records[0].offset != kPreambleSize) {
    return Status::AtOffset(StatusCode::kDataLoss, in_path, kPreambleSize,
                            "the header is damaged; nothing can be recovered without it");
  }
  RecordRef ref;
  VRG_ASSIGN_OR_RETURN(const std::string head, ReadRecordAt(*file, kPreambleSize, &ref));
  VRG_ASSIGN_OR_RETURN(const RecordingHeader header,
                       ParseHeaderPayload(head, in_path, kPreambleSize, nullptr));

  const std::string tmp = out_path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(tmp + ": cannot create: " + std::strerror(errno));
  std::string buf = EncodePreamble();
  AppendRecord(RecordType::kHeader, head, &buf);
  uint64_t written = 0;
  Status io;
  auto flush = [&]() {
    size_t done = 0;
    while (io.ok() && done < buf.size()) {
      const ssize_t n = ::write(fd, buf.data() + done, buf.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        io = Status::IoError(tmp + ": write failed: " + std::strerror(n < 0 ? errno : EIO));
      else
        done += static_cast<size_t>(n);
    }
    written += buf.size();
    buf.clear();
  };
  RecoverReport r;
  r.damaged_bytes = scan.damaged_bytes;
  std::vector<uint64_t> frame_offsets;
  nlohmann::json metrics = nullptr;
  int64_t last_index = -1;
  for (size_t k = 1; k < scan.records.size() && io.ok(); ++k) {
    const RecordRef& rec = scan.records[k];
    VRG_ASSIGN_OR_RETURN(const std::string payload, ReadRecordAt(*file, rec.offset, &ref));
    const uint64_t at = rec.offset + kRecordHeaderSize;
    if (rec.type == kInputType) {
      if (!DecodeInput(payload, at).ok()) {
        ++r.skipped_records;
        continue;
      }
      ++r.inputs;
    } else if (rec.type == kFrameType) {
      StatusOr<FrameRecord> f = DecodeFrame(payload, at, header.garment.vertex_count());
      if (!f.ok() || static_cast<int64_t>(f->index) <= last_index) {
        ++r.skipped_records;
        continue;
      }
      last_index = f->index;
      ++r.frames;
      frame_offsets.push_back(written + buf.size());
    } else {
      if (rec.type == kFooterType) {
        r.had_footer = true;
        nlohmann::json fj = nlohmann::json::parse(payload, nullptr, false);
        if (fj.is_object() && fj.contains("episode_metrics")) metrics = fj["episode_metrics"];
      }
      continue;
    }
    AppendRecord(static_cast<RecordType>(rec.type), payload, &buf);
    if (buf.size() > (4u << 20)) flush();
  }
  nlohmann::json footer;
  footer["frames"] = frame_offsets.size();
  footer["frame_offsets"] = frame_offsets;
  footer["inputs"] = r.inputs;
  footer["episode_metrics"] = metrics;
  footer["recovered"] = {{"from", in_path},
                         {"damaged_bytes", scan.damaged_bytes},
                         {"problems", scan.problems.size()},
                         {"skipped_records", r.skipped_records},
                         {"had_footer", r.had_footer}};
  const uint64_t footer_offset = written + buf.size();
  AppendRecord(RecordType::kFooter, footer.dump(), &buf);
  buf += EncodeTrailer(footer_offset);
  flush();
  if (io.ok() && ::fsync(fd) != 0)
    io = Status::IoError(tmp + ": fsync failed: " + std::strerror(errno));
  ::close(fd);
  if (io.ok() && ::rename(tmp.c_str(), out_path.c_str()) != 0)
    io = Status::IoError(out_path + ": rename failed: " + std::strerror(errno));
  if (!io.ok()) {
    ::unlink(tmp.c_str());
    return io;
  }
  return r;
}

}  // namespace vrg
