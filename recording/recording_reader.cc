#include "recording/recording_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vrg {
namespace {

Status At(const std::string& file, uint64_t offset, const std::string& what) {
  return Status::AtOffset(StatusCode::kDataLoss, file, static_cast<int64_t>(offset), what);
}

uint32_t Le32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Validates a record header at `offset` given its first 16 bytes; no payload check.
bool PlausibleHeader(const std::string& h, uint64_t offset, uint64_t file_size, RecordRef* ref,
                     std::string* why) {
  if (h.size() < kRecordHeaderSize) {
    *why = "truncated record header (" + std::to_string(h.size()) + " of 16 bytes)";
    return false;
  }
  if (Le32(h.data()) != kRecordSync) {
    *why = "no record sync word";
    return false;
  }
  ref->offset = offset;
  ref->type = Le32(h.data() + 4);
  ref->length = Le32(h.data() + 8);
  if (ref->type < 1 || ref->type > 4) {
    *why = "unknown record type " + std::to_string(ref->type);
    return false;
  }
  if (ref->length > kMaxRecordPayload) {
    *why = "record length " + std::to_string(ref->length) + " exceeds the format's limit";
    return false;
  }
  if (ref->end() > file_size) {
    *why = std::string(RecordTypeName(ref->type)) +
           " record truncated: " + std::to_string(file_size - offset - kRecordHeaderSize) + " of " +
           std::to_string(ref->length) + " payload bytes present";
    return false;
  }
  return true;
}

}  // namespace

// ---- RecordFile

StatusOr<std::unique_ptr<RecordFile>> RecordFile::Open(const std::string& path) {
  std::unique_ptr<RecordFile> f(new RecordFile());
  f->path_ = path;
  f->fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (f->fd_ < 0) {
    const std::string why = std::strerror(errno);
    return errno == ENOENT ? Status::NotFound(path + ": no such file")
                           : Status::IoError(path + ": cannot open: " + why);
  }
  struct stat st;
  if (::fstat(f->fd_, &st) != 0)
    return Status::IoError(path + ": stat failed: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return Status::InvalidArgument(path + ": not a regular file");
  f->size_ = static_cast<uint64_t>(st.st_size);
  return f;
}

RecordFile::~RecordFile() {
  if (fd_ >= 0) ::close(fd_);
}

StatusOr<std::string> RecordFile::Read(uint64_t offset, size_t n) const {
  std::string out;
  if (offset >= size_) return out;
  n = static_cast<size_t>(std::min<uint64_t>(n, size_ - offset));
  out.resize(n);
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, &out[done], n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0)
      return Status::IoError(path_ + ": byte " + std::to_string(offset + done) +
                             ": read failed: " + std::strerror(errno));
    if (r == 0) break;
    done += static_cast<size_t>(r);
  }
  out.resize(done);
  return out;
}

StatusOr<std::string> ReadRecordAt(const RecordFile& file, uint64_t offset, RecordRef* ref) {
  VRG_ASSIGN_OR_RETURN(const std::string head, file.Read(offset, kRecordHeaderSize));
  std::string why;
  if (!PlausibleHeader(head, offset, file.size(), ref, &why)) return At(file.path(), offset, why);
  VRG_ASSIGN_OR_RETURN(std::string payload, file.Read(offset + kRecordHeaderSize, ref->length));
  if (payload.size() != ref->length) return At(file.path(), offset, "record truncated");
  if (RecordCrc(ref->type, payload) != Le32(head.data() + 12)) {
    return At(file.path(), offset,
              std::string(RecordTypeName(ref->type)) + " record checksum mismatch");
  }
  return payload;
}

// ---- scanning

Status CheckPreamble(const RecordFile& file) {
  StatusOr<std::string> pre = file.Read(0, kPreambleSize);
  if (!pre.ok()) return pre.status();
  const std::string& p = *pre;
  if (p.size() < 8 || std::memcmp(p.data(), kRecordingMagic, 8) != 0)
    return At(file.path(), 0, "not a VR-Garment recording (expected the magic \"VRGREC\\r\\n\")");
  if (p.size() < kPreambleSize) return At(file.path(), 8, "truncated preamble");
  const uint32_t version = Le32(p.data() + 8);
  if (version != kRecordingFormatVersion) {
    return At(file.path(), 8,
              "format version " + std::to_string(version) +
                  " is not supported (this build reads version " +
                  std::to_string(kRecordingFormatVersion) + ")");
  }
  return Status::Ok();
}

StatusOr<ScanResult> ScanRecording(const RecordFile& file) {
  ScanResult r;
  r.file_size = file.size();
  VRG_RETURN_IF_ERROR(CheckPreamble(file));
  // The trailer, if closed cleanly.
  uint64_t end = file.size();
  if (file.size() >= kPreambleSize + kTrailerSize) {
    VRG_ASSIGN_OR_RETURN(const std::string t, file.Read(file.size() - kTrailerSize, kTrailerSize));
    if (t.size() == kTrailerSize && std::memcmp(t.data() + 8, kRecordingEndMagic, 8) == 0) {
      uint64_t footer_offset;
      std::memcpy(&footer_offset, t.data(), 8);
      end = file.size() - kTrailerSize;
      r.footer_offset = footer_offset;
    }
  }
  uint64_t off = kPreambleSize;
  while (off < end) {
    RecordRef ref;
    StatusOr<std::string> rec = ReadRecordAt(file, off, &ref);
    if (rec.ok() && ref.end() <= end) {
      r.records.push_back(ref);
      off = ref.end();
      continue;
    }
    r.problems.push_back({off, rec.ok() ? "record overlaps the trailer" : rec.status().message()});
    // Resynchronise: the next offset holding a valid record.
    const uint64_t bad_start = off;
    bool found = false;
    for (uint64_t pos = off + 1; pos + kRecordHeaderSize <= end && !found;) {
      VRG_ASSIGN_OR_RETURN(const std::string chunk, file.Read(pos, 1 << 20));
      if (chunk.size() < 4) break;
      for (size_t i = 0; i + 4 <= chunk.size(); ++i) {
        if (Le32(chunk.data() + i) != kRecordSync) continue;
        RecordRef cand;
        if (ReadRecordAt(file, pos + i, &cand).ok() && cand.end() <= end) {
          off = pos + i;
          found = true;
          break;
        }
      }
      if (!found) pos += chunk.size() - 3;
    }
    if (!found) off = end;
    r.damaged_bytes += off - bad_start;
  }
  if (r.footer_offset != 0) {
    r.trailer_ok = !r.records.empty() && r.records.back().offset == r.footer_offset &&
                   r.records.back().type == static_cast<uint32_t>(RecordType::kFooter);
    if (!r.trailer_ok)
      r.problems.push_back({file.size() - kTrailerSize, "trailer does not point at the footer"});
  }
  return r;
}

// ---- RecordingReader

StatusOr<RecordingHeader> ParseHeaderPayload(const std::string& payload, const std::string& file,
                                             uint64_t offset, nlohmann::json* json_out) {
  nlohmann::json j = nlohmann::json::parse(payload, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return At(file, offset + kRecordHeaderSize, "header is not valid JSON");
  VRG_ASSIGN_OR_RETURN(RecordingHeader h, RecordingHeaderFromJson(j, file));
  if (json_out) *json_out = std::move(j);
  return h;
}

StatusOr<std::unique_ptr<RecordingReader>> RecordingReader::Open(const std::string& path) {
  std::unique_ptr<RecordingReader> rd(new RecordingReader());
  VRG_ASSIGN_OR_RETURN(rd->file_, RecordFile::Open(path));
  const RecordFile& file = *rd->file_;
  VRG_RETURN_IF_ERROR(CheckPreamble(file));
  RecordRef ref;
  StatusOr<std::string> head = ReadRecordAt(file, kPreambleSize, &ref);
  if (!head.ok()) return head.status().WithContext("header");
  if (ref.type != static_cast<uint32_t>(RecordType::kHeader))
    return At(path, kPreambleSize, "the first record is not the header");
  VRG_ASSIGN_OR_RETURN(rd->header_,
                       ParseHeaderPayload(*head, path, kPreambleSize, &rd->header_json_));
  rd->first_record_after_header_ = ref.end();

  // Fast path: the footer's index.
  if (file.size() >= ref.end() + kTrailerSize) {
    VRG_ASSIGN_OR_RETURN(const std::string t, file.Read(file.size() - kTrailerSize, kTrailerSize));
    if (std::memcmp(t.data() + 8, kRecordingEndMagic, 8) == 0) {
      uint64_t footer_offset;
      std::memcpy(&footer_offset, t.data(), 8);
      RecordRef fref;
      StatusOr<std::string> footer = ReadRecordAt(file, footer_offset, &fref);
      if (footer.ok() && fref.type == static_cast<uint32_t>(RecordType::kFooter)) {
        nlohmann::json fj = nlohmann::json::parse(*footer, nullptr, false);
        if (fj.is_object() && fj.contains("frame_offsets") && fj["frame_offsets"].is_array()) {
          bool ok = true;
          for (const auto& o : fj["frame_offsets"]) {
            if (!o.is_number_unsigned() || o.get<uint64_t>() >= footer_offset) ok = false;
          }
          if (ok) {
            rd->frame_offsets_ = fj["frame_offsets"].get<std::vector<uint64_t>>();
            rd->footer_ = std::move(fj);
            rd->complete_ = true;
            return rd;
          }
        }
      }
    }
  }
  // Rebuild the index by scanning.
  VRG_ASSIGN_OR_RETURN(const ScanResult scan, ScanRecording(file));
  rd->index_rebuilt_ = true;
  rd->damaged_bytes_ = scan.damaged_bytes;
  for (const RecordRef& r : scan.records) {
    if (r.offset < rd->first_record_after_header_) continue;
    if (r.type == static_cast<uint32_t>(RecordType::kFrame)) rd->frame_offsets_.push_back(r.offset);
    if (r.type == static_cast<uint32_t>(RecordType::kInput) ||
        r.type == static_cast<uint32_t>(RecordType::kFrame))
      rd->records_.push_back(r);
  }
  return rd;
}

nlohmann::json RecordingReader::episode_metrics() const {
  if (footer_.is_object() && footer_.contains("episode_metrics")) return footer_["episode_metrics"];
  return nullptr;
}

StatusOr<FrameRecord> RecordingReader::ReadFrame(int64_t i) const {
  if (i < 0 || i >= frames())
    return Status::InvalidArgument(path() + ": frame " + std::to_string(i) + " out of range [0, " +
                                   std::to_string(frames()) + ")");
  RecordRef ref;
  VRG_ASSIGN_OR_RETURN(const std::string payload, ReadRecordAt(*file_, frame_offsets_[i], &ref));
  if (ref.type != static_cast<uint32_t>(RecordType::kFrame))
    return At(path(), ref.offset,
              "index points at a " + std::string(RecordTypeName(ref.type)) + " record");
  StatusOr<FrameRecord> f =
      DecodeFrame(payload, ref.offset + kRecordHeaderSize, header_.garment.vertex_count());
  if (!f.ok()) return f.status().WithContext(path());
  return f;
}

StatusOr<std::optional<RecordingReader::Record>> RecordingReader::NextRecord(Cursor* cursor) const {
  for (;;) {
    RecordRef ref;
    std::string payload;
    if (index_rebuilt_) {
      if (cursor->index >= records_.size()) return std::optional<Record>();
      VRG_ASSIGN_OR_RETURN(payload, ReadRecordAt(*file_, records_[cursor->index].offset, &ref));
      ++cursor->index;
    } else {
      if (cursor->offset >= file_->size() - kTrailerSize) return std::optional<Record>();
      VRG_ASSIGN_OR_RETURN(payload, ReadRecordAt(*file_, cursor->offset, &ref));
      if (ref.type == static_cast<uint32_t>(RecordType::kFooter)) return std::optional<Record>();
      cursor->offset = ref.end();
    }
    const uint64_t at = ref.offset + kRecordHeaderSize;
    Record record;
    record.offset = ref.offset;
    if (ref.type == static_cast<uint32_t>(RecordType::kInput)) {
      StatusOr<InputRecord> in = DecodeInput(payload, at);
      if (!in.ok()) return in.status().WithContext(path());
      record.input = std::move(*in);
      return std::optional<Record>(std::move(record));
    }
    if (ref.type == static_cast<uint32_t>(RecordType::kFrame)) {
      StatusOr<FrameRecord> f = DecodeFrame(payload, at, header_.garment.vertex_count());
      if (!f.ok()) return f.status().WithContext(path());
      record.frame = std::move(*f);
      return std::optional<Record>(std::move(record));
    }
  }
}

Status RecordingReader::ForEach(
    const std::function<Status(const InputRecord*, const FrameRecord*)>& fn) const {
  Cursor cursor = FirstRecord();
  for (;;) {
    VRG_ASSIGN_OR_RETURN(const std::optional<Record> record, NextRecord(&cursor));
    if (!record) return Status::Ok();
    VRG_RETURN_IF_ERROR(record->input ? fn(&*record->input, nullptr)
                                      : fn(nullptr, &*record->frame));
  }
}

}  // namespace vrg
