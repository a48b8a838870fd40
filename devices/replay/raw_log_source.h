// The pilot replayed from a raw device log (devices/replay/raw_log.h).
#pragma once

#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "devices/bridge/bridge_receiver.h"
#include "devices/bridge/bridge_source.h"
#include "devices/hand_source.h"
#include "devices/replay/raw_log.h"

namespace vrg {

// The pilot replayed from a raw log (devices/replay/raw_log.h) that a live session wrote: its
// bridge datagrams go through the same filter and pilot state as live ones, each when the clock has
// advanced as far past the first Poll() as the datagram arrived after the log's first record. On a
// FakeClock (record --input replay:FILE) a replay runs as fast as the simulator allows and is
// deterministic: two replays of one log give bit-identical recordings.
class RawLogHandSource : public HandSource {
 public:
  // Gloves are composed with the skeleton scale the log's header names (1 when it has none).
  static StatusOr<std::unique_ptr<RawLogHandSource>> Open(const std::string& path,
                                                          double stale_s = 0.25);
  void Poll(int64_t as_of_ns) override;
  const std::array<HandInput, 2>& hands() const override { return pilot_.hands(); }
  int64_t last_data_ns() const override { return pilot_.last_data_ns(); }
  std::string description() const override { return "replay:" + path_; }
  HeadsetPose headset() const override { return pilot_.headset(); }
  const BridgeStats& stats() const { return filter_.stats(); }
  std::vector<DeviceNotice> TakeDeviceNotices() override { return pilot_.TakeGaps(); }
  nlohmann::json StatsJson() const override;
  // The log's host time the last Poll() reached (the first datagram's at the first Poll, then
  // as far on as the clock has advanced); INT64_MIN before any Poll. Paces the log's other
  // devices (RawLogHidBackend::SetGate) on the same time line.
  int64_t log_time_ns() const { return log_time_ns_; }
  // Datagrams not yet delivered; the log's own damage, if any ("" when it was read whole).
  size_t remaining() const { return datagrams_.size() - next_; }
  const std::string& truncated() const { return truncated_; }

 private:
  RawLogHandSource(int64_t stale_ns, const GloveSkeleton& glove) : pilot_(stale_ns, glove) {}
  std::string path_;
  std::vector<RawRecord> datagrams_;  // the log's kBridgeDatagram records, in file order
  std::string truncated_;
  size_t next_ = 0;
  int64_t anchor_ns_ = -1;  // clock time of the first Poll
  int64_t log_time_ns_ = std::numeric_limits<int64_t>::min();
  BridgeDatagramFilter filter_;
  BridgePilotState pilot_;
};

}  // namespace vrg
