#include "devices/replay/raw_log_source.h"

#include <algorithm>

namespace vrg {

nlohmann::json RawLogHandSource::StatsJson() const { return {{"bridge", stats().ToJson()}}; }

StatusOr<std::unique_ptr<RawLogHandSource>> RawLogHandSource::Open(const std::string& path,
                                                                   double stale_s) {
  VRG_ASSIGN_OR_RETURN(RawLog log, ReadRawLog(path));
  double glove_scale = 1;
  const nlohmann::json header = nlohmann::json::parse(log.header_json, nullptr, false);
  if (header.is_object() && header.contains("devices") && header["devices"].is_array()) {
    for (const nlohmann::json& d : header["devices"]) {
      if (!d.is_object() || d.value("kind", "") != "bridge" || !d.contains("glove_scale")) continue;
      if (!d["glove_scale"].is_number() || !(d["glove_scale"].get<double>() > 0)) {
        return Status::AtField(StatusCode::kDataLoss, path, "header devices[bridge].glove_scale",
                               "must be a positive number");
      }
      glove_scale = d["glove_scale"].get<double>();
    }
  }
  std::unique_ptr<RawLogHandSource> s(new RawLogHandSource(static_cast<int64_t>(stale_s * 1e9),
                                                           GloveSkeleton().Scaled(glove_scale)));
  s->path_ = path;
  s->truncated_ = log.DamageSummary();
  for (RawRecord& r : log.records) {
    if (r.kind == RawKind::kBridgeDatagram) s->datagrams_.push_back(std::move(r));
  }
  if (s->datagrams_.empty()) {
    return Status::InvalidArgument(path + ": no pose-bridge datagrams to replay" +
                                   (log.truncated.empty() ? "" : " (" + log.truncated + ")"));
  }
  for (size_t i = 1; i < s->datagrams_.size(); ++i) {
    if (s->datagrams_[i].host_ns < s->datagrams_[i - 1].host_ns) {
      return Status::AtField(StatusCode::kDataLoss, path,
                             "record " + std::to_string(i) + " host_monotonic_ns",
                             "goes back in time");
    }
  }
  return s;
}

void RawLogHandSource::Poll(int64_t as_of_ns) {
  if (anchor_ns_ < 0) anchor_ns_ = as_of_ns;
  const int64_t first_ns = datagrams_.front().host_ns;
  log_time_ns_ = first_ns + (as_of_ns - anchor_ns_);
  while (next_ < datagrams_.size() &&
         anchor_ns_ + (datagrams_[next_].host_ns - first_ns) <= as_of_ns) {
    const RawRecord& r = datagrams_[next_++];
    const std::optional<BridgePacket> p =
        filter_.Accept(reinterpret_cast<const uint8_t*>(r.bytes.data()), r.bytes.size());
    if (p) pilot_.Push(BridgeSample{anchor_ns_ + (r.host_ns - first_ns), *p});
  }
  pilot_.Advance(as_of_ns);
}

}  // namespace vrg
