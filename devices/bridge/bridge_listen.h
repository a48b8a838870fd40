// Listening to the pose bridge for a while and reporting what arrived (`vrgarment devices
// bridge-listen`): the receiver's counters, and per stream its role, name, packets by message type
// and rate. A sender can be checked against it before a session.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "devices/bridge/bridge_receiver.h"

namespace vrg {

struct BridgeListenReport {
  uint16_t port = 0;  // where it listened
  BridgeStats stats;
  std::string last_error;  // the receiver's last parse error
  struct Stream {
    uint16_t id = 0;
    std::string role, name;                  // from its stream_info, if one came
    std::map<std::string, int64_t> packets;  // by message type name
    double rate_hz = 0;                      // samples (not stream_info) over their host-time span
  };
  std::vector<Stream> streams;  // by id
  nlohmann::json ToJson() const;
};

// Receives on `options` for `seconds`; `on_listening` (may be null) gets the port once bound.
StatusOr<BridgeListenReport> ListenToBridge(const BridgeReceiverOptions& options, double seconds,
                                            const std::function<void(uint16_t port)>& on_listening);

}  // namespace vrg
