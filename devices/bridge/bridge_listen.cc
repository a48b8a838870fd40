#include "devices/bridge/bridge_listen.h"

#include <chrono>
#include <thread>

#include "core/time.h"

namespace vrg {

nlohmann::json BridgeListenReport::ToJson() const {
  nlohmann::json j = stats.ToJson();
  j["port"] = port;
  j["last_error"] = last_error;
  j["streams"] = nlohmann::json::array();
  for (const Stream& s : streams) {
    j["streams"].push_back({{"stream", s.id},
                            {"role", s.role},
                            {"name", s.name},
                            {"packets", s.packets},
                            {"rate_hz", s.rate_hz}});
  }
  return j;
}

StatusOr<BridgeListenReport> ListenToBridge(
    const BridgeReceiverOptions& options, double seconds,
    const std::function<void(uint16_t port)>& on_listening) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<BridgeReceiver> receiver,
                       BridgeReceiver::Start(options));
  if (on_listening) on_listening(receiver->port());
  struct Seen {
    BridgeListenReport::Stream stream;
    int64_t first_ns = -1, last_ns = -1;
  };
  std::map<uint16_t, Seen> seen;
  const int64_t end = MonotonicNowNs() + static_cast<int64_t>(seconds * 1e9);
  BridgeSample sample;
  while (MonotonicNowNs() < end) {
    bool any = false;
    while (receiver->Pop(&sample)) {
      any = true;
      Seen& s = seen[sample.packet.stream];
      ++s.stream.packets[BridgeMessageName(sample.packet.type)];
      if (sample.packet.type == BridgeMessage::kStreamInfo) {
        s.stream.role = BridgeRoleName(sample.packet.info.role);
        s.stream.name = sample.packet.info.name;
        continue;
      }
      if (s.first_ns < 0) s.first_ns = sample.host_time_ns;
      s.last_ns = sample.host_time_ns;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  BridgeListenReport r;
  r.port = receiver->port();
  r.stats = receiver->stats();
  r.last_error = receiver->last_error();
  for (auto& [id, s] : seen) {
    int64_t samples = 0;
    for (const auto& [type, n] : s.stream.packets) samples += type == "stream_info" ? 0 : n;
    const double span = s.last_ns > s.first_ns ? (s.last_ns - s.first_ns) * 1e-9 : 0;
    s.stream.id = id;
    s.stream.rate_hz = span > 0 ? (samples - 1) / span : 0;
    r.streams.push_back(std::move(s.stream));
  }
  return r;
}

}  // namespace vrg
