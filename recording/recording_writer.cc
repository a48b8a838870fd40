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
  w->buffer_ = EncodePreamble();
  AppendRecord(RecordType::kHeader, RecordingHeaderToJson(header).dump(), &w->buffer_);
  VRG_RETURN_IF_ERROR(w->Flush());
  VRG_RETURN_IF_ERROR(w->Sync());
  return w;
}

RecordingWriter::~RecordingWriter() {
  if (fd_ >= 0) {
    if (!closed_ && failed_.ok()) (void)Flush();
    ::close(fd_);
  }
}

Status RecordingWriter::Flush() {
  if (!failed_.ok()) return failed_;
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      failed_ = Status::IoError(path_ + ": byte " + std::to_string(file_offset_ + done) +
                                ": write failed: " + std::strerror(err) +
                                " (the frames before this point are recoverable with "
                                "`vrgarment recording recover`)");
      file_offset_ += done;
      buffer_.clear();
      return failed_;
    }
    done += static_cast<size_t>(n);
  }
  file_offset_ += done;
  buffer_.clear();
  last_flush_ns_ = last_time_ns_;
  return Status::Ok();
}

Status RecordingWriter::Sync() {
  if (!failed_.ok()) return failed_;
  if (::fdatasync(fd_) != 0) {
    failed_ = Status::IoError(path_ + ": fdatasync failed: " + std::strerror(errno));
    return failed_;
  }
  last_sync_ns_ = last_time_ns_;
  return Status::Ok();
}

Status RecordingWriter::Append(RecordType type, const std::string& payload, int64_t time_ns) {
  if (!failed_.ok()) return failed_;
  if (closed_) return Status::Internal(path_ + ": append after Close()");
  if (payload.size() > kMaxRecordPayload)
    return Status::InvalidArgument(path_ + ": record of " + std::to_string(payload.size()) +
                                   " bytes exceeds the format's limit");
  if (type == RecordType::kFrame) frame_offsets_.push_back(bytes());
  AppendRecord(type, payload, &buffer_);
  last_time_ns_ = time_ns;
  if (time_ns - last_flush_ns_ >= SecondsToNs(options_.flush_interval_s) ||
      buffer_.size() >= options_.max_buffer_bytes) {
    VRG_RETURN_IF_ERROR(Flush());
  }
  if (time_ns - last_sync_ns_ >= SecondsToNs(options_.sync_interval_s)) VRG_RETURN_IF_ERROR(Sync());
  return Status::Ok();
}

Status RecordingWriter::AppendInput(const InputRecord& input) {
  const int64_t start = MonotonicNowNs();
  ++inputs_;
  if (first_substep_ < 0) first_substep_ = input.substep;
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
  if (!failed_.ok()) return failed_;
  if (closed_) return Status::Ok();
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
  VRG_RETURN_IF_ERROR(Flush());
  VRG_RETURN_IF_ERROR(Sync());
  closed_ = true;
  if (::close(fd_) != 0) {
    fd_ = -1;
    return Status::IoError(path_ + ": close failed: " + std::strerror(errno));
  }
  fd_ = -1;
  return Status::Ok();
}

}  // namespace vrg
