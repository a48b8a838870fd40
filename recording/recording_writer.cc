#include "recording/recording_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/options.h"
#include "core/time.h"

namespace vrg {

Status RecordingWriterOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOptionRange("flush_interval_s", flush_interval_s, 1e-3, 10));
  VRG_RETURN_IF_ERROR(CheckOptionRange("sync_interval_s", sync_interval_s, flush_interval_s, 600));
  return CheckOption(max_buffer_bytes >= (64u << 10), "max_buffer_bytes", "must be >= 65536");
}

StatusOr<std::unique_ptr<RecordingWriter>> RecordingWriter::Create(
    const std::string& path, const RecordingHeader& header, const RecordingWriterOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  std::unique_ptr<RecordingWriter> w(new RecordingWriter());
  w->path_ = path;
  w->options_ = options;
  w->fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (w->fd_ < 0) {
    return Status::IoError(path + ": cannot create: " + std::strerror(errno) +
                           (errno == EEXIST ? " (recordings are never overwritten)" : ""));
  }
  w->io_ = std::thread([p = w.get()] { p->IoLoop(); });
  w->buffer_ = EncodePreamble();
  AppendRecord(RecordType::kHeader, RecordingHeaderToJson(header).dump(), &w->buffer_);
  w->Flush(/*sync=*/true);
  return w;
}

RecordingWriter::~RecordingWriter() {
  if (io_.joinable()) {
    if (!closed_) Flush(/*sync=*/false);
    StopIo();
  }
  if (fd_ >= 0) ::close(fd_);
}

void RecordingWriter::Flush(bool sync) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!buffer_.empty()) {
      handed_ += buffer_.size();
      pending_.push_back(std::move(buffer_));
      buffer_ = std::string();
      if (!free_.empty()) {
        buffer_.swap(free_.back());
        free_.pop_back();
      }
    }
    sync_requested_ |= sync;
  }
  buffer_.clear();
  cv_.notify_one();
}

Status RecordingWriter::IoStatus() {
  std::lock_guard<std::mutex> lock(mu_);
  return io_status_;
}

void RecordingWriter::StopIo() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_one();
  io_.join();
}

void RecordingWriter::IoLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [&] { return stop_ || !pending_.empty() || sync_requested_; });
    if (pending_.empty() && !sync_requested_ && stop_) return;
    std::vector<std::string> batch;
    batch.swap(pending_);
    const bool sync = sync_requested_;
    sync_requested_ = false;
    const bool failed = !io_status_.ok();
    const uint64_t offset = written_;
    lock.unlock();
    Status status;
    uint64_t done_total = 0;
    for (const std::string& chunk : batch) {
      if (failed || !status.ok()) break;
      size_t done = 0;
      while (done < chunk.size()) {
        const ssize_t n = ::write(fd_, chunk.data() + done, chunk.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          const int err = n < 0 ? errno : EIO;
          status = Status::IoError(path_ + ": byte " + std::to_string(offset + done_total + done) +
                                   ": write failed: " + std::strerror(err) +
                                   " (the frames before this point are recoverable with "
                                   "`vrgarment recording recover`)");
          break;
        }
        done += static_cast<size_t>(n);
      }
      done_total += done;
    }
    if (!failed && status.ok() && sync && ::fdatasync(fd_) != 0)
      status = Status::IoError(path_ + ": fdatasync failed: " + std::strerror(errno));
    lock.lock();
    for (std::string& chunk : batch) {
      if (free_.size() >= 4) break;
      chunk.clear();
      free_.push_back(std::move(chunk));
    }
    written_ += done_total;
    if (io_status_.ok() && !status.ok()) io_status_ = status;
  }
}

Status RecordingWriter::Append(RecordType type, const std::string& payload, int64_t time_ns) {
  VRG_RETURN_IF_ERROR(IoStatus());
  if (closed_) return Status::Internal(path_ + ": append after Close()");
  if (payload.size() > kMaxRecordPayload)
    return Status::InvalidArgument(path_ + ": record of " + std::to_string(payload.size()) +
                                   " bytes exceeds the format's limit");
  if (type == RecordType::kFrame) frame_offsets_.push_back(bytes());
  AppendRecord(type, payload, &buffer_);
  last_time_ns_ = time_ns;
  const bool sync = time_ns - last_sync_ns_ >= SecondsToNs(options_.sync_interval_s);
  if (sync || time_ns - last_flush_ns_ >= SecondsToNs(options_.flush_interval_s) ||
      buffer_.size() >= options_.max_buffer_bytes) {
    Flush(sync);
    last_flush_ns_ = time_ns;
    if (sync) last_sync_ns_ = time_ns;
  }
  return Status::Ok();
}

Status RecordingWriter::AppendInput(const InputRecord& input) {
  const int64_t start = MonotonicNowNs();
  ++inputs_;
  last_substep_ = std::max(last_substep_, input.substep);
  const Status s = Append(RecordType::kInput, EncodeInput(input), input.time_ns);
  busy_ns_ += MonotonicNowNs() - start;
  return s;
}

Status RecordingWriter::AppendFrame(FrameRecord frame) {
  const int64_t start = MonotonicNowNs();
  frame.index = static_cast<uint32_t>(frame_offsets_.size());
  last_substep_ = std::max(last_substep_, frame.substep);
  const Status s = Append(RecordType::kFrame, EncodeFrame(frame), frame.time_ns);
  busy_ns_ += MonotonicNowNs() - start;
  return s;
}

Status RecordingWriter::Close(const nlohmann::json& episode_metrics) {
  if (closed_) return Status::Ok();
  VRG_RETURN_IF_ERROR(IoStatus());
  nlohmann::json footer;
  footer["frames"] = frame_offsets_.size();
  footer["frame_offsets"] = frame_offsets_;
  footer["inputs"] = inputs_;
  footer["last_substep"] = last_substep_;
  footer["end_time_ns"] = last_time_ns_;
  footer["episode_metrics"] = episode_metrics;
  const uint64_t footer_offset = bytes();
  AppendRecord(RecordType::kFooter, footer.dump(), &buffer_);
  buffer_ += EncodeTrailer(footer_offset);
  Flush(/*sync=*/true);
  StopIo();
  closed_ = true;
  VRG_RETURN_IF_ERROR(IoStatus());
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) return Status::IoError(path_ + ": close failed: " + std::strerror(errno));
  return Status::Ok();
}

}  // namespace vrg
