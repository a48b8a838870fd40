#include "devices/bridge/bridge_receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/options.h"
#include "core/time.h"

namespace vrg {
namespace {

constexpr int kWindow = 64;
constexpr int32_t kRestartDistance = 1024;

Status SocketError(const std::string& what) {
  return Status::IoError(what + ": " + std::strerror(errno));
}

StatusOr<sockaddr_in> Address(const std::string& host, uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    return Status::InvalidArgument("bridge: '" + host + "' is not an IPv4 address");
  }
  return a;
}

}  // namespace

SequenceTracker::Verdict SequenceTracker::Observe(uint32_t seq) {
  if (!started_) {
    // Everything before the first packet counts as seen: a stray older packet is a duplicate.
    started_ = true;
    last_ = seq;
    window_ = ~uint64_t{0};
    return Verdict::kAccept;
  }
  const int32_t ahead = static_cast<int32_t>(seq - last_);  // wraps correctly
  if (ahead > 0) {
    lost_ += ahead - 1;
    window_ = ahead >= kWindow ? 1 : (window_ << ahead) | 1;
    last_ = seq;
    return Verdict::kAccept;
  }
  const int64_t behind = -int64_t{ahead};  // ahead may be INT32_MIN: exactly half the ring away
  if (behind < kWindow) {
    const uint64_t bit = uint64_t{1} << behind;
    if (window_ & bit) return Verdict::kDuplicate;
    window_ |= bit;
    lost_ = std::max<int64_t>(0, lost_ - 1);
    ++reordered_;
    return Verdict::kLate;
  }
  if (behind > kRestartDistance) {
    last_ = seq;
    window_ = ~uint64_t{0};
    return Verdict::kRestart;
  }
  ++reordered_;  // older than the window: very late, counted lost already
  lost_ = std::max<int64_t>(0, lost_ - 1);
  return Verdict::kLate;
}

BridgeClockMap::BridgeClockMap(int64_t window_ns, int64_t jump_ns, size_t capacity)
    : window_ns_(window_ns), jump_ns_(jump_ns), ring_(std::max<size_t>(capacity, 2)) {}

int64_t BridgeClockMap::offset_ns() const { return size_ > 0 ? At(0).delta_ns : 0; }

void BridgeClockMap::Observe(int64_t sender_ns, int64_t arrival_ns) {
  const int64_t delta = arrival_ns - sender_ns;
  if (size_ > 0 && delta - At(0).delta_ns > jump_ns_) {
    size_ = 0;  // the sender's clock went back (a restart): start over
    ++resets_;
  }
  // Monotonic queue for the sliding minimum: drop samples that can never be the minimum again...
  while (size_ > 0 && At(size_ - 1).delta_ns >= delta) --size_;
  // ...and those older than the window (or the oldest, when full).
  while (size_ > 0 && (At(0).arrival_ns < arrival_ns - window_ns_ || size_ == ring_.size())) {
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  ring_[(head_ + size_) % ring_.size()] = {arrival_ns, delta};
  ++size_;
}

std::optional<BridgePacket> BridgeDatagramFilter::Accept(const uint8_t* data, size_t size) {
  ++stats_.datagrams;
  StatusOr<BridgePacket> p = ParseBridgePacket(data, size);
  if (!p.ok()) {
    ++stats_.garbage;
    last_error_ = p.status().message();
    return std::nullopt;
  }
  SequenceTracker& t = streams_[p->stream];
  const int64_t lost_before = t.lost(), reordered_before = t.reordered();
  const SequenceTracker::Verdict v = t.Observe(p->sequence);
  stats_.lost += t.lost() - lost_before;
  stats_.reordered += t.reordered() - reordered_before;
  if (v == SequenceTracker::Verdict::kDuplicate) {
    ++stats_.duplicates;
    return std::nullopt;
  }
  if (v == SequenceTracker::Verdict::kLate) return std::nullopt;
  if (v == SequenceTracker::Verdict::kRestart) ++stats_.restarts;
  ++stats_.accepted;
  return *std::move(p);
}

BridgeLogSummary SummarizeBridgeLog(const std::vector<RawRecord>& records) {
  BridgeLogSummary s;
  BridgeDatagramFilter filter;
  int64_t first_ns = 0, last_ns = 0;
  bool any = false;
  for (const RawRecord& r : records) {
    if (r.kind != RawKind::kBridgeDatagram) continue;
    if (!any) first_ns = r.host_ns;
    any = true;
    last_ns = r.host_ns;
    const std::optional<BridgePacket> p =
        filter.Accept(reinterpret_cast<const uint8_t*>(r.bytes.data()), r.bytes.size());
    if (!p) continue;
    s.pose_messages += p->type == BridgeMessage::kPose;
    s.hand_messages += p->type == BridgeMessage::kHand;
    s.glove_messages += p->type == BridgeMessage::kGlove;
    s.info_messages += p->type == BridgeMessage::kStreamInfo;
  }
  s.stats = filter.stats();
  s.duration_s = 1e-9 * static_cast<double>(last_ns - first_ns);
  return s;
}

Status BridgeReceiverOptions::Check() const {
  if (ring_slots < 2 || ring_slots > (1u << 20)) {
    return Status::InvalidArgument("BridgeReceiverOptions.ring_slots: must be in [2, 2^20]");
  }
  VRG_RETURN_IF_ERROR(CheckOptionRange("BridgeReceiverOptions.receive_buffer_bytes",
                                       receive_buffer_bytes, 1024, 1 << 28));
  return Address(host, port).status();
}

StatusOr<std::unique_ptr<BridgeReceiver>> BridgeReceiver::Start(const BridgeReceiverOptions& o) {
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(sockaddr_in addr, Address(o.host, o.port));
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return SocketError("bridge: socket");
  // Room for bursts while the reader thread is descheduled (the kernel caps it at rmem_max), and
  // the kernel's count of what it dropped anyway delivered with every datagram.
  const int rcvbuf = o.receive_buffer_bytes, one = 1;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one));
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const Status st = SocketError("bridge: bind " + o.host + ":" + std::to_string(o.port));
    close(fd);
    return st;
  }
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  std::unique_ptr<BridgeReceiver> r(new BridgeReceiver(fd, ntohs(addr.sin_port), o));
  r->thread_ = std::thread([p = r.get()] { p->Run(); });
  return r;
}

BridgeReceiver::~BridgeReceiver() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  close(fd_);
}

void BridgeReceiver::Run() {
  std::vector<uint8_t> buf(65536);
  pollfd pfd{fd_, POLLIN, 0};
  while (!stop_.load(std::memory_order_relaxed)) {
    if (poll(&pfd, 1, 20) <= 0) continue;  // wakes every 20 ms to see stop_
    iovec iov{buf.data(), buf.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) continue;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t dropped = 0;  // cumulative since the socket was made
        std::memcpy(&dropped, CMSG_DATA(c), sizeof(dropped));
        kernel_dropped_.store(dropped, std::memory_order_relaxed);
      }
    }
    const int64_t now = MonotonicNowNs();
    if (raw_log_ != nullptr) {
      RawRecord record;
      record.kind = RawKind::kBridgeDatagram;
      record.stream = raw_stream_;
      record.host_ns = now;
      record.bytes.assign(reinterpret_cast<const char*>(buf.data()), static_cast<size_t>(n));
      if (!raw_log_->Append(record).ok()) raw_log_errors_.fetch_add(1, std::memory_order_relaxed);
    }
    const int64_t garbage_before = filter_.stats().garbage;
    std::optional<BridgePacket> p = filter_.Accept(buf.data(), static_cast<size_t>(n));
    const BridgeStats& f = filter_.stats();
    datagrams_.store(f.datagrams, std::memory_order_relaxed);
    garbage_.store(f.garbage, std::memory_order_relaxed);
    duplicates_.store(f.duplicates, std::memory_order_relaxed);
    reordered_.store(f.reordered, std::memory_order_relaxed);
    lost_.store(f.lost, std::memory_order_relaxed);
    restarts_.store(f.restarts, std::memory_order_relaxed);
    if (!p) {
      if (f.garbage > garbage_before) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        last_error_ = filter_.last_error();
      }
      continue;
    }
    if (ring_.TryPush(BridgeSample{now, *std::move(p)})) {
      accepted_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

BridgeStats BridgeReceiver::stats() const {
  BridgeStats s;
  s.datagrams = datagrams_.load();
  s.accepted = accepted_.load();
  s.garbage = garbage_.load();
  s.duplicates = duplicates_.load();
  s.reordered = reordered_.load();
  s.lost = lost_.load();
  s.restarts = restarts_.load();
  s.ring_overflow = static_cast<int64_t>(ring_.overflow());
  s.kernel_dropped = kernel_dropped_.load();
  return s;
}

std::string BridgeReceiver::last_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

StatusOr<std::unique_ptr<BridgeSender>> BridgeSender::Connect(const std::string& host,
                                                              uint16_t port) {
  VRG_ASSIGN_OR_RETURN(sockaddr_in addr, Address(host, port));
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return SocketError("bridge sender: socket");
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const Status st = SocketError("bridge sender: connect " + host + ":" + std::to_string(port));
    close(fd);
    return st;
  }
  return std::unique_ptr<BridgeSender>(new BridgeSender(fd));
}

BridgeSender::~BridgeSender() { close(fd_); }

Status BridgeSender::SendBytes(const std::vector<uint8_t>& bytes) {
  if (send(fd_, bytes.data(), bytes.size(), 0) < 0) {
    // Nobody listening yet (ECONNREFUSED from a previous datagram) is not an error for UDP.
    if (errno == ECONNREFUSED) return Status::Ok();
    return SocketError("bridge sender: send");
  }
  return Status::Ok();
}

Status BridgeSender::Send(BridgePacket packet) {
  packet.sequence = next_sequence_[packet.stream]++;
  buffer_.clear();
  EncodeBridgePacket(packet, &buffer_);
  return SendBytes(buffer_);
}

Status ParseUdpAddress(const std::string& text, std::string* host, uint16_t* port) {
  std::string rest = text;
  if (rest.rfind("udp://", 0) == 0) rest = rest.substr(6);
  const size_t colon = rest.rfind(':');
  auto bad = [&] {
    return Status::InvalidArgument("'" + text +
                                   "': expected udp://HOST:PORT, e.g. "
                                   "udp://127.0.0.1:7788");
  };
  if (colon == std::string::npos || colon == 0) return bad();
  char* end = nullptr;
  const long p = std::strtol(rest.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || end == rest.c_str() + colon + 1 || p < 0 || p > 65535) return bad();
  *host = rest.substr(0, colon);
  *port = static_cast<uint16_t>(p);
  return Address(*host, *port).status();
}

nlohmann::json BridgeStats::ToJson() const {
  return {{"datagrams", datagrams},
          {"accepted", accepted},
          {"garbage", garbage},
          {"duplicates", duplicates},
          {"reordered", reordered},
          {"lost", lost},
          {"restarts", restarts},
          {"ring_overflow", ring_overflow},
          {"kernel_dropped", kernel_dropped}};
}

nlohmann::json BridgeLogSummary::ToJson() const {
  nlohmann::json j = stats.ToJson();
  j.erase("ring_overflow");
  j.erase("kernel_dropped");
  j["pose_messages"] = pose_messages;
  j["hand_messages"] = hand_messages;
  j["glove_messages"] = glove_messages;
  j["info_messages"] = info_messages;
  j["duration_s"] = duration_s;
  return j;
}

}  // namespace vrg
