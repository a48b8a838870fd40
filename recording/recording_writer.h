// Appends records to a new .vrgrec file: crash-safe by construction. Records are only ever
// appended; buffered data reaches the kernel at least every `flush_interval_s` of recording time
// (so a killed process loses at most that much), and the disk every `sync_interval_s`. The caller
// (the VR loop) only encodes into a buffer; write(2) and fdatasync(2) run on the writer's own I/O
// thread, so a slow disk never stalls a frame. An I/O error is sticky and returned by the next
// call, naming the file and byte offset. Close()
// writes the footer (frame index + episode metrics) and the trailer; a file without them is still
// readable (the reader rebuilds the index by scanning) and `recording recover` salvages it.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/status.h"
#include "recording/record_format.h"
#include "recording/recording_header.h"

namespace vrg {

struct RecordingWriterOptions {
  double flush_interval_s = 0.25;      // recording time between write(2)s; (0, 10]
  double sync_interval_s = 5;          // recording time between fdatasync(2)s; [flush, 600]
  size_t max_buffer_bytes = 8u << 20;  // flush earlier when this much is buffered; >= 64 KiB
  Status Check() const;
};

class RecordingWriter {
 public:
  // Creates `path` (never overwrites: an existing file is an error) and writes the preamble and
  // the header, flushed.
  static StatusOr<std::unique_ptr<RecordingWriter>> Create(const std::string& path,
                                                           const RecordingHeader& header,
                                                           const RecordingWriterOptions& options);
  ~RecordingWriter();  // without Close(): flushes what is buffered, writes no footer
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  Status AppendInput(const InputRecord& input);
  // Sets frame.index to the next frame number.
  Status AppendFrame(FrameRecord frame);
  // Writes the footer and trailer, syncs and closes. `episode_metrics` may be null.
  Status Close(const nlohmann::json& episode_metrics);

  const std::string& path() const { return path_; }
  int64_t frames() const { return static_cast<int64_t>(frame_offsets_.size()); }
  int64_t inputs() const { return inputs_; }
  uint64_t bytes() const { return handed_ + buffer_.size(); }
  // Wall time the caller spent in Append* (encoding and hand-over; ns), for the benchmark.
  int64_t busy_ns() const { return busy_ns_; }

 private:
  RecordingWriter() = default;
  Status Append(RecordType type, const std::string& payload, int64_t time_ns);
  // Hands the buffer to the I/O thread (and asks it to sync).
  void Flush(bool sync);
  Status IoStatus();
  // Stops the I/O thread after it has written (and synced) everything handed to it.
  void StopIo();
  void IoLoop();

  std::string path_;
  RecordingWriterOptions options_;
  int fd_ = -1;
  std::string buffer_;
  uint64_t handed_ = 0;  // bytes handed to the I/O thread

  // Shared with the I/O thread.
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::string> pending_;
  std::vector<std::string> free_;  // written buffers, reused (no fresh pages on the VR thread)
  bool sync_requested_ = false, stop_ = false;
  Status io_status_;  // sticky
  uint64_t written_ = 0;
  std::thread io_;
  std::vector<uint64_t> frame_offsets_;
  int64_t inputs_ = 0;
  int64_t last_time_ns_ = 0, last_flush_ns_ = 0, last_sync_ns_ = 0;
  int64_t last_substep_ = 0;
  int64_t busy_ns_ = 0;
  bool closed_ = false;
};

}  // namespace vrg
