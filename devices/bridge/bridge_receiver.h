// The receive side of the pose bridge (schemas/BRIDGE.md): a reader thread on a UDP socket parses
// datagrams, sorts out loss, reordering, duplicates, sender restarts and garbage per stream, and
// hands accepted packets to the VR loop through a lock-free SPSC ring; the VR loop never blocks.
// BridgeSender is the matching send side (the reference sender, tests).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/status.h"
#include "devices/bridge/bridge_protocol.h"
#include "devices/replay/raw_log.h"
#include "devices/spsc_ring.h"

namespace vrg {

// Per-stream sequence bookkeeping with a 64-packet window (the anti-replay window of IPsec):
// newer packets are accepted (the gap counted as lost), a packet inside the window is a
// duplicate if seen, else late (it was counted lost; now counted reordered, and dropped: the VR
// loop already moved past it); a packet far older than the window means the sender restarted.
class SequenceTracker {
 public:
  enum class Verdict { kAccept, kDuplicate, kLate, kRestart };
  Verdict Observe(uint32_t sequence);
  int64_t lost() const { return lost_; }
  int64_t reordered() const { return reordered_; }

 private:
  bool started_ = false;
  uint32_t last_ = 0;
  uint64_t window_ = 0;  // bit k: last_ - k was seen
  int64_t lost_ = 0, reordered_ = 0;
};

// Maps a sender's monotonic clock onto the host's from one-way traffic (no ping/pong needed): the
// offset is the smallest (arrival - sender_time) over the last `window_ns` of arrivals. Transport
// delay is never negative and its minimum over a window is its fixed part (a fraction of a
// millisecond on loopback or a LAN), so queueing jitter is rejected and slow drift between the two
// clocks is followed; a delay far above the minimum (`jump_ns`) means the sender's clock jumped (a
// restart) and starts the estimate over. Fixed capacity: no allocation after construction.
class BridgeClockMap {
 public:
  explicit BridgeClockMap(int64_t window_ns = 2'000'000'000, int64_t jump_ns = 500'000'000,
                          size_t capacity = 4096);
  void Observe(int64_t sender_ns, int64_t arrival_ns);
  bool valid() const { return size_ > 0; }
  int64_t offset_ns() const;  // host - sender; 0 before any observation
  // The sender time on the host clock (never later than the newest sample's arrival).
  int64_t ToHost(int64_t sender_ns) const { return sender_ns + offset_ns(); }
  int64_t resets() const { return resets_; }

 private:
  struct Entry {
    int64_t arrival_ns, delta_ns;
  };
  const Entry& At(size_t i) const { return ring_[(head_ + i) % ring_.size()]; }
  int64_t window_ns_, jump_ns_;
  std::vector<Entry> ring_;  // deltas increase from front (the minimum) to back
  size_t head_ = 0, size_ = 0;
  int64_t resets_ = 0;
};

struct BridgeStats {
  int64_t datagrams = 0;  // received
  int64_t accepted = 0;   // passed to the consumer
  int64_t garbage = 0;    // failed to parse (bad magic, CRC, length, values)
  int64_t duplicates = 0;
  int64_t reordered = 0;      // arrived after a newer packet of the same stream (dropped)
  int64_t lost = 0;           // sequence numbers never seen
  int64_t restarts = 0;       // a stream's sequence jumped far back (sender restarted)
  int64_t ring_overflow = 0;  // accepted but dropped because the consumer fell behind
  // Dropped by the kernel before we could read them, the socket's receive buffer being full
  // (Linux's SO_RXQ_OVFL counter; live receivers only, 0 in replays).
  int64_t kernel_dropped = 0;
  nlohmann::json ToJson() const;  // every counter by its name
};

// The receiver's logic for one datagram, without the socket: parse, then per-stream sequence
// bookkeeping. The reader thread and the replay of raw logs (recorder/) share it, so a replayed
// stream meets exactly the checks a live one did. Single-threaded.
class BridgeDatagramFilter {
 public:
  // The packet if it is to be passed on; nullopt for garbage, duplicates and late packets.
  std::optional<BridgePacket> Accept(const uint8_t* data, size_t size);
  // `accepted` counts packets passed on; ring_overflow stays 0 (no ring here).
  const BridgeStats& stats() const { return stats_; }
  const std::string& last_error() const { return last_error_; }

 private:
  std::map<uint16_t, SequenceTracker> streams_;
  BridgeStats stats_;
  std::string last_error_;
};

// What a raw log's pose-bridge datagrams (RawKind::kBridgeDatagram) hold, through the filter.
struct BridgeLogSummary {
  BridgeStats stats;
  int64_t pose_messages = 0, hand_messages = 0, glove_messages = 0, info_messages = 0;  // by type
  double duration_s = 0;  // first to last datagram (host clock)
  // The filter's counters (no ring_overflow: no ring), the messages by type and the duration.
  nlohmann::json ToJson() const;
};
BridgeLogSummary SummarizeBridgeLog(const std::vector<RawRecord>& records);

struct BridgeSample {
  int64_t host_time_ns = 0;  // MonotonicNowNs() when the datagram arrived
  BridgePacket packet;
};

struct BridgeReceiverOptions {
  std::string host = "127.0.0.1";  // loopback by default; "0.0.0.0" listens on every interface
  uint16_t port = 0;               // 0: an ephemeral port (see BridgeReceiver::port())
  size_t ring_slots = 1024;        // ~1 s of a 90 Hz headset, two hands and 4 trackers
  // The socket's receive buffer (bytes; the kernel caps it at net.core.rmem_max); [1024, 2^28].
  int receive_buffer_bytes = 1 << 20;
  // When set (it must outlive the receiver), every datagram is appended as it arrived, before
  // parsing, as RawKind::kBridgeDatagram on `raw_stream`: the session can be replayed bit for bit.
  RawLogWriter* raw_log = nullptr;
  uint16_t raw_stream = 0;
  Status Check() const;
};

class BridgeReceiver {
 public:
  static StatusOr<std::unique_ptr<BridgeReceiver>> Start(const BridgeReceiverOptions& options);
  ~BridgeReceiver();  // stops and joins the reader thread
  BridgeReceiver(const BridgeReceiver&) = delete;
  BridgeReceiver& operator=(const BridgeReceiver&) = delete;

  uint16_t port() const { return port_; }
  // Consumer side (one thread): the next accepted packet, false when none is waiting.
  bool Pop(BridgeSample* sample) { return ring_.TryPop(sample); }
  BridgeStats stats() const;
  std::string last_error() const;  // the most recent garbage datagram's parse error
  int64_t raw_log_errors() const { return raw_log_errors_.load(); }  // appends that failed

 private:
  BridgeReceiver(int fd, uint16_t port, const BridgeReceiverOptions& o)
      : fd_(fd), port_(port), ring_(o.ring_slots), raw_log_(o.raw_log), raw_stream_(o.raw_stream) {}
  void Run();
  int fd_;
  uint16_t port_;
  SpscRing<BridgeSample> ring_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  // Written by the reader thread only; read through stats().
  RawLogWriter* raw_log_;
  uint16_t raw_stream_;
  std::atomic<int64_t> datagrams_{0}, accepted_{0}, garbage_{0}, duplicates_{0}, reordered_{0},
      lost_{0}, restarts_{0}, raw_log_errors_{0}, kernel_dropped_{0};
  BridgeDatagramFilter filter_;     // reader thread only
  mutable std::mutex error_mutex_;  // not on the VR loop's path
  std::string last_error_;
};

class BridgeSender {
 public:
  static StatusOr<std::unique_ptr<BridgeSender>> Connect(const std::string& host, uint16_t port);
  ~BridgeSender();
  // Sends one datagram (any bytes: tests send garbage too).
  Status SendBytes(const std::vector<uint8_t>& bytes);
  // Encodes and sends; the sequence number of each stream is filled in and advanced here.
  Status Send(BridgePacket packet);

 private:
  explicit BridgeSender(int fd) : fd_(fd) {}
  int fd_;
  std::map<uint16_t, uint32_t> next_sequence_;
  std::vector<uint8_t> buffer_;
};

// "udp://HOST:PORT" (or "HOST:PORT") -> host, port; errors name the text.
Status ParseUdpAddress(const std::string& text, std::string* host, uint16_t* port);

}  // namespace vrg
