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
#include <string>
#include <thread>

#include "core/status.h"
#include "devices/bridge_protocol.h"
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

struct BridgeStats {
  int64_t datagrams = 0;  // received
  int64_t accepted = 0;   // passed to the consumer
  int64_t garbage = 0;    // failed to parse (bad magic, CRC, length, values)
  int64_t duplicates = 0;
  int64_t reordered = 0;      // arrived after a newer packet of the same stream (dropped)
  int64_t lost = 0;           // sequence numbers never seen
  int64_t restarts = 0;       // a stream's sequence jumped far back (sender restarted)
  int64_t ring_overflow = 0;  // accepted but dropped because the consumer fell behind
};

struct BridgeSample {
  int64_t host_time_ns = 0;  // MonotonicNowNs() when the datagram arrived
  BridgePacket packet;
};

struct BridgeReceiverOptions {
  std::string host = "127.0.0.1";  // loopback by default; "0.0.0.0" listens on every interface
  uint16_t port = 0;               // 0: an ephemeral port (see BridgeReceiver::port())
  size_t ring_slots = 1024;        // ~1 s of a 90 Hz headset, two hands and 4 trackers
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

 private:
  BridgeReceiver(int fd, uint16_t port, size_t slots) : fd_(fd), port_(port), ring_(slots) {}
  void Run();
  int fd_;
  uint16_t port_;
  SpscRing<BridgeSample> ring_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  // Written by the reader thread only; read through stats().
  std::atomic<int64_t> datagrams_{0}, accepted_{0}, garbage_{0}, duplicates_{0}, reordered_{0},
      lost_{0}, restarts_{0};
  std::map<uint16_t, SequenceTracker> streams_;  // reader thread only
  mutable std::mutex error_mutex_;               // not on the VR loop's path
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
