// The pose bridge's reference sender (schemas/BRIDGE.md): a recording's hands and headset sent
// over UDP at their recorded times (`vrgarment devices bridge-send`), as 26-joint hands or as
// gloves with wrist trackers. Held hands and headset are repeated at a tracking system's rate.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"

namespace vrg {

struct BridgeSendOptions {
  std::string recording;
  std::string to = "udp://127.0.0.1:7788";
  double speed = 1;  // recording time per wall time; 0: as fast as possible (no repeats)
  bool no_headset = false;
  // Each hand as a glove (finger bones fitted to the recorded fingertips) and its wrist tracker.
  bool gloves = false;
  double hand_rate_hz = 90;  // held hands and headset are repeated this often (wall time)
};

struct BridgeSendReport {
  std::string recording, to;  // to: HOST:PORT
  int64_t hand_packets = 0, pose_packets = 0;
  double wall_s = 0, speed = 1;
  nlohmann::json ToJson() const;
};

StatusOr<BridgeSendReport> SendRecordingOverBridge(const BridgeSendOptions& options);

}  // namespace vrg
