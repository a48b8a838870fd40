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

// CheckRecording's pass over the records after the header: what each says, in order.
class RecordChecker {
 public:
  RecordChecker(const std::string& path, int64_t vertices, CheckReport* r)
      : path_(path), vertices_(vertices), r_(r) {}

  void Check(const RecordRef& rec, const std::string& payload) {
    const uint64_t at = rec.offset + kRecordHeaderSize;
    if (saw_footer_) Add(rec.offset, "record after the footer");
    if (rec.type == kHeaderType) {
      Add(rec.offset, "a second header record");
    } else if (rec.type == kInputType) {
      CheckInput(rec, DecodeInput(payload, at));
    } else if (rec.type == kFrameType) {
      CheckFrame(rec, DecodeFrame(payload, at, vertices_));
    } else if (rec.type == kFooterType) {
      saw_footer_ = true;
      CheckFooter(rec, payload);
    }
  }
  bool saw_footer() const { return saw_footer_; }

 private:
  void Add(uint64_t offset, const std::string& what) { r_->problems.push_back({offset, what}); }

  void CheckInput(const RecordRef& rec, const StatusOr<InputRecord>& in) {
    if (!in.ok()) return Add(rec.offset, Problem(in.status(), path_));
    ++r_->inputs;
    if (in->substep < last_substep_)
      Add(rec.offset, "input substep " + std::to_string(in->substep) + " goes backwards");
    last_substep_ = in->substep;
  }

  void CheckFrame(const RecordRef& rec, const StatusOr<FrameRecord>& f) {
    if (!f.ok()) return Add(rec.offset, Problem(f.status(), path_));
    ++r_->frames;
    frame_offsets_.push_back(rec.offset);
    if (static_cast<int64_t>(f->index) <= last_index_)
      Add(rec.offset, "frame index " + std::to_string(f->index) + " does not increase");
    if (f->time_ns < last_time_)
      Add(rec.offset, "frame time_ns " + std::to_string(f->time_ns) + " goes backwards");
    nlohmann::json ev = nlohmann::json::parse(f->events_json, nullptr, false);
    if (ev.is_discarded() || !ev.is_array())
      Add(rec.offset, "frame " + std::to_string(f->index) + ": events are not a JSON array");
    last_index_ = f->index;
    last_time_ = f->time_ns;
  }

  // The footer's frame index must match the frame records before it.
  void CheckFooter(const RecordRef& rec, const std::string& payload) {
    nlohmann::json fj = nlohmann::json::parse(payload, nullptr, false);
    if (fj.is_discarded() || !fj.is_object()) return Add(rec.offset, "footer is not a JSON object");
    if (!fj.contains("frame_offsets") || !fj["frame_offsets"].is_array() ||
        !fj.contains("frames") || !fj["frames"].is_number_unsigned()) {
      return Add(rec.offset, "footer lacks 'frames' or 'frame_offsets'");
    }
    std::vector<uint64_t> offsets;
    for (const auto& o : fj["frame_offsets"])
      offsets.push_back(o.is_number_unsigned() ? o.get<uint64_t>() : 0);
    if (offsets != frame_offsets_ || fj["frames"].get<uint64_t>() != frame_offsets_.size())
      Add(rec.offset, "footer's frame index does not match the frame records");
  }

  const std::string& path_;
  const int64_t vertices_;
  CheckReport* r_;
  int64_t last_index_ = -1, last_time_ = INT64_MIN, last_substep_ = -1;
  std::vector<uint64_t> frame_offsets_;
  bool saw_footer_ = false;
};

// A new file written through a buffer, then fsynced and renamed into place; the first error is
// kept and later writes do nothing.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {}
  ~AtomicFileWriter() {
    if (fd_ >= 0) ::close(fd_);
    if (!renamed_) ::unlink(tmp_.c_str());
  }
  Status Open() {
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::IoError(tmp_ + ": cannot create: " + std::strerror(errno));
    return Status::Ok();
  }
  // Bytes written so far, buffered ones included.
  uint64_t size() const { return written_ + buf_.size(); }
  std::string* buffer() { return &buf_; }
  const Status& status() const { return io_; }
  void Flush() {
    size_t done = 0;
    while (io_.ok() && done < buf_.size()) {
      const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        io_ = Status::IoError(tmp_ + ": write failed: " + std::strerror(n < 0 ? errno : EIO));
      else
        done += static_cast<size_t>(n);
    }
    written_ += buf_.size();
    buf_.clear();
  }
  Status Commit() {
    Flush();
    if (io_.ok() && ::fsync(fd_) != 0)
      io_ = Status::IoError(tmp_ + ": fsync failed: " + std::strerror(errno));
    ::close(fd_);
    fd_ = -1;
    if (io_.ok() && ::rename(tmp_.c_str(), path_.c_str()) != 0)
      io_ = Status::IoError(path_ + ": rename failed: " + std::strerror(errno));
    renamed_ = io_.ok();
    return io_;
  }

 private:
  const std::string path_, tmp_;
  int fd_ = -1;
  std::string buf_;
  uint64_t written_ = 0;
  Status io_;
  bool renamed_ = false;
};

// Recover writes a new file: never the original, never one that exists.
Status CheckRecoverOutput(const std::string& in_path, const std::string& out_path) {
  struct stat st_in, st_out;
  if (::stat(out_path.c_str(), &st_out) != 0) return Status::Ok();
  if (::stat(in_path.c_str(), &st_in) == 0 && st_in.st_ino == st_out.st_ino)
    return Status::InvalidArgument(out_path + ": recover writes a new file, never the original");
  return Status::InvalidArgument(out_path + ": already exists (recover never overwrites)");
}

// The recovered file's footer: its frame index and what recovery found.
std::string RecoveredFooter(const std::string& in_path, const ScanResult& scan,
                            const RecoverReport& r, const std::vector<uint64_t>& frame_offsets,
                            const nlohmann::json& metrics, const nlohmann::json& gaps) {
  nlohmann::json footer;
  footer["frames"] = frame_offsets.size();
  footer["frame_offsets"] = frame_offsets;
  footer["inputs"] = r.inputs;
  footer["episode_metrics"] = metrics;
  footer["recovered"] = {{"from", in_path},
                         {"damaged_bytes", scan.damaged_bytes},
                         {"problems", scan.problems.size()},
                         {"skipped_records", r.skipped_records},
                         {"had_footer", r.had_footer},
                         {"gaps", gaps}};
  return footer.dump();
}

}  // namespace

StatusOr<CheckReport> CheckRecording(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordFile> file, RecordFile::Open(path));
  VRG_ASSIGN_OR_RETURN(const ScanResult scan, ScanRecording(*file));
  CheckReport r;
  r.problems = scan.problems;
  r.damaged_bytes = scan.damaged_bytes;
  if (scan.records.empty() || scan.records[0].type != kHeaderType ||
      scan.records[0].offset != kPreambleSize) {
    r.problems.push_back({kPreambleSize, "the first record is not an intact header"});
    return r;
  }
  RecordRef ref;
  VRG_ASSIGN_OR_RETURN(const std::string head, ReadRecordAt(*file, kPreambleSize, &ref));
  StatusOr<RecordingHeader> header = ParseHeaderPayload(head, path, kPreambleSize, nullptr);
  if (!header.ok()) {
    r.problems.push_back({kPreambleSize + kRecordHeaderSize, Problem(header.status(), path)});
    return r;
  }
  RecordChecker checker(path, header->garment.vertex_count(), &r);
  for (size_t k = 1; k < scan.records.size(); ++k) {
    VRG_ASSIGN_OR_RETURN(const std::string payload,
                         ReadRecordAt(*file, scan.records[k].offset, &ref));
    checker.Check(scan.records[k], payload);
  }
  r.complete = checker.saw_footer() && scan.trailer_ok;
  if (!r.complete) {
    r.problems.push_back(
        {scan.file_size,
         "not closed cleanly (no footer/trailer): `vrgarment recording recover` salvages the "
         "intact frames"});
  }
  return r;
}

StatusOr<RecoverReport> RecoverRecording(const std::string& in_path, const std::string& out_path) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordFile> file, RecordFile::Open(in_path));
  VRG_RETURN_IF_ERROR(CheckRecoverOutput(in_path, out_path));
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

  AtomicFileWriter out(out_path);
  VRG_RETURN_IF_ERROR(out.Open());
  *out.buffer() = EncodePreamble();
  AppendRecord(RecordType::kHeader, head, out.buffer());
  RecoverReport r;
  r.damaged_bytes = scan.damaged_bytes;
  std::vector<uint64_t> frame_offsets;
  nlohmann::json metrics = nullptr;
  int64_t last_index = -1;
  // Where records went missing: the source's byte range and the frame (of the new file) after it,
  // so a replay knows where its inputs stop being whole.
  nlohmann::json gaps = nlohmann::json::array();
  uint64_t expected = scan.records[0].end();
  auto note_gap = [&](uint64_t from, uint64_t to) {
    if (!gaps.empty() && gaps.back()["source_to"] == from)
      gaps.back()["source_to"] = to;
    else
      gaps.push_back({{"source_from", from}, {"source_to", to}, {"before_frame", r.frames}});
  };
  for (size_t k = 1; k < scan.records.size() && out.status().ok(); ++k) {
    const RecordRef& rec = scan.records[k];
    if (rec.offset != expected) note_gap(expected, rec.offset);
    expected = rec.end();
    VRG_ASSIGN_OR_RETURN(const std::string payload, ReadRecordAt(*file, rec.offset, &ref));
    const uint64_t at = rec.offset + kRecordHeaderSize;
    if (rec.type == kInputType) {
      if (!DecodeInput(payload, at).ok()) {
        ++r.skipped_records;
        note_gap(rec.offset, rec.end());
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
      frame_offsets.push_back(out.size());
    } else {
      if (rec.type == kFooterType) {
        r.had_footer = true;
        nlohmann::json fj = nlohmann::json::parse(payload, nullptr, false);
        if (fj.is_object() && fj.contains("episode_metrics")) metrics = fj["episode_metrics"];
      }
      continue;
    }
    AppendRecord(static_cast<RecordType>(rec.type), payload, out.buffer());
    if (out.buffer()->size() > (4u << 20)) out.Flush();
  }
  const uint64_t footer_offset = out.size();
  AppendRecord(RecordType::kFooter, RecoveredFooter(in_path, scan, r, frame_offsets, metrics, gaps),
               out.buffer());
  *out.buffer() += EncodeTrailer(footer_offset);
  VRG_RETURN_IF_ERROR(out.Commit());
  return r;
}

nlohmann::json CheckReport::ToJson() const {
  nlohmann::json list = nlohmann::json::array();
  for (const ScanProblem& p : problems)
    list.push_back({{"offset", p.offset}, {"message", p.message}});
  return {{"ok", ok()},       {"complete", complete},           {"frames", frames},
          {"inputs", inputs}, {"damaged_bytes", damaged_bytes}, {"problems", list}};
}

nlohmann::json RecoverReport::ToJson() const {
  return {{"frames", frames},
          {"inputs", inputs},
          {"skipped_records", skipped_records},
          {"damaged_bytes", damaged_bytes},
          {"had_footer", had_footer}};
}

}  // namespace vrg
