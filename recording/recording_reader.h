// Reads .vrgrec files: random access by frame through the footer's index, or — when the file was
// not closed cleanly — through an index rebuilt by scanning every record. Every record read is
// checked (sync word, type, length, CRC, payload layout); errors name the file and byte offset.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "recording/record_format.h"
#include "recording/recording_header.h"

namespace vrg {

// An open file read with pread(2); errors name the path.
class RecordFile {
 public:
  static StatusOr<std::unique_ptr<RecordFile>> Open(const std::string& path);
  ~RecordFile();
  const std::string& path() const { return path_; }
  uint64_t size() const { return size_; }
  // Exactly `n` bytes at `offset`, or fewer at the end of the file.
  StatusOr<std::string> Read(uint64_t offset, size_t n) const;

 private:
  RecordFile() = default;
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

struct RecordRef {
  uint64_t offset = 0;  // of the record's 16-byte header
  uint32_t type = 0;
  uint32_t length = 0;  // payload bytes
  uint64_t end() const { return offset + kRecordHeaderSize + length; }
};

// Reads and verifies one record at `offset` (DataLoss naming the offset when it is damaged).
StatusOr<std::string> ReadRecordAt(const RecordFile& file, uint64_t offset, RecordRef* ref);

struct ScanProblem {
  uint64_t offset = 0;
  std::string message;
};

struct ScanResult {
  std::vector<RecordRef> records;  // intact records, in file order
  std::vector<ScanProblem> problems;
  bool trailer_ok = false;  // closed cleanly: trailer present and pointing at a footer record
  uint64_t footer_offset = 0;
  uint64_t file_size = 0;
  uint64_t damaged_bytes = 0;  // bytes skipped while resynchronising
};

// The magic and the format version (DataLoss naming byte 0 or 8).
Status CheckPreamble(const RecordFile& file);

// Checks the preamble (an error for a file that is not a recording or has an unknown version),
// then walks every record, verifying checksums; after a damaged record it resynchronises on the
// next valid sync word, so later records survive.
StatusOr<ScanResult> ScanRecording(const RecordFile& file);

class RecordingReader {
 public:
  static StatusOr<std::unique_ptr<RecordingReader>> Open(const std::string& path);

  const std::string& path() const { return file_->path(); }
  const RecordingHeader& header() const { return header_; }
  const nlohmann::json& header_json() const { return header_json_; }
  // Closed cleanly: a valid footer and trailer.
  bool complete() const { return complete_; }
  // The index came from scanning (no usable footer).
  bool index_rebuilt() const { return index_rebuilt_; }
  // Bytes the scan skipped over damaged records (0 when complete or cleanly cut off).
  uint64_t damaged_bytes() const { return damaged_bytes_; }
  const nlohmann::json& footer() const { return footer_; }  // null when incomplete
  nlohmann::json episode_metrics() const;                   // null when absent
  int64_t frames() const { return static_cast<int64_t>(frame_offsets_.size()); }
  uint64_t file_size() const { return file_->size(); }
  StatusOr<FrameRecord> ReadFrame(int64_t i) const;
  // Calls `fn` for every input and frame record in file order (stops at the first error from
  // `fn` or from a damaged record).
  Status ForEach(const std::function<Status(const InputRecord*, const FrameRecord*)>& fn) const;

  // The same records pulled one at a time: an input or a frame record.
  struct Record {
    std::optional<InputRecord> input;
    std::optional<FrameRecord> frame;
    uint64_t offset = 0;  // of the record's header in the file
  };
  // Where the next record is; from FirstRecord().
  struct Cursor {
    size_t index = 0;     // into the scanned index (index_rebuilt())
    uint64_t offset = 0;  // in the file (otherwise)
  };
  Cursor FirstRecord() const { return {0, first_record_after_header_}; }
  // The record at `cursor`, which moves past it; nullopt after the last (an error for a damaged
  // record).
  StatusOr<std::optional<Record>> NextRecord(Cursor* cursor) const;

 private:
  RecordingReader() = default;
  std::unique_ptr<RecordFile> file_;
  RecordingHeader header_;
  nlohmann::json header_json_;
  nlohmann::json footer_;
  std::vector<uint64_t> frame_offsets_;
  std::vector<RecordRef> records_;  // all records when scanned; empty when from the footer
  uint64_t first_record_after_header_ = 0;
  uint64_t damaged_bytes_ = 0;
  bool complete_ = false, index_rebuilt_ = false;
};

// Parses and validates the header record's payload.
StatusOr<RecordingHeader> ParseHeaderPayload(const std::string& payload, const std::string& file,
                                             uint64_t offset, nlohmann::json* json_out);

}  // namespace vrg
