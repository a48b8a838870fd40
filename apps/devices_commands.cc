// `vrgarment devices pcap`: what a usbmon capture holds, and the Vive IMU streams decoded from it.
// `vrgarment devices bridge-send|bridge-listen`: the pose bridge's reference sender and a receiver
// that summarises what arrives.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <tuple>

#include "apps/commands.h"
#include "core/time.h"
#include "devices/bridge/bridge_receiver.h"
#include "devices/hid/fake_hid.h"
#include "devices/hid/hid_backend.h"
#include "devices/hid/usbmon_pcap.h"
#include "devices/replay/raw_log.h"
#include "devices/vive/vive_capture.h"
#include "devices/vive/vive_device.h"
#include "devices/vive/vive_imu.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

int RunPcap(const std::string& file, bool json) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(file);
  if (!c.ok()) return ReportError(c.status().message());
  // Interrupt-IN completions per (bus, device, endpoint), by report id.
  std::map<std::tuple<int, int, int>, std::map<int, int64_t>> streams;
  for (const UsbPacket& p : c->packets) {
    if (p.event == 'C' && p.transfer == 1 && (p.endpoint & 0x80) && p.status == 0 &&
        !p.data.empty())
      ++streams[{p.bus, p.device, p.endpoint}][static_cast<uint8_t>(p.data[0])];
  }
  nlohmann::json out = {{"file", file},
                        {"link_type", c->link_type},
                        {"packets", c->packets.size()},
                        {"streams", nlohmann::json::array()}};
  for (const auto& [key, ids] : streams) {
    const auto [bus, dev, ep] = key;
    nlohmann::json s = {
        {"bus", bus}, {"device", dev}, {"endpoint", ep}, {"report_ids", nlohmann::json::object()}};
    for (const auto& [id, n] : ids) s["report_ids"][std::to_string(id)] = n;
    if (ids.count(0x20)) {
      ViveImuDecoder dec;
      std::vector<ViveImuSample> samples;
      for (const UsbPacket* p : InterruptIn(*c, bus, dev, ep)) {
        if (static_cast<uint8_t>(p->data[0]) == 0x20 && p->data.size() == kViveImuReportSize)
          (void)dec.Add(p->data, &samples);
      }
      const double seconds =
          samples.size() > 1 ? (samples.back().device_ns - samples.front().device_ns) * 1e-9 : 0;
      s["vive_imu"] = {{"samples", samples.size()},
                       {"lost_samples", dec.lost_samples()},
                       {"duplicate_reports", dec.duplicate_reports()},
                       {"seconds", seconds},
                       {"rate_hz", seconds > 0 ? (samples.size() - 1) / seconds : 0}};
    }
    out["streams"].push_back(s);
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: usbmon link type %u, %zu packets\n", file.c_str(), c->link_type,
              c->packets.size());
  for (const auto& s : out["streams"]) {
    std::printf("  bus %d device %d endpoint 0x%02x:", s["bus"].get<int>(), s["device"].get<int>(),
                s["endpoint"].get<int>());
    for (const auto& [id, n] : s["report_ids"].items())
      std::printf(" report 0x%02x x%lld", std::stoi(id), static_cast<long long>(n.get<int64_t>()));
    std::printf("\n");
    if (s.contains("vive_imu")) {
      const auto& v = s["vive_imu"];
      std::printf("    Vive IMU: %lld samples over %.1f s (%.0f Hz), %lld lost\n",
                  static_cast<long long>(v["samples"].get<int64_t>()), v["seconds"].get<double>(),
                  v["rate_hz"].get<double>(),
                  static_cast<long long>(v["lost_samples"].get<int64_t>()));
    }
  }
  return 0;
}

// VR HID devices: HTC (0x0bb4) and Valve (0x28de) vendor ids.
int RunList(const std::string& capture, bool json) {
  std::unique_ptr<HidBackend> backend;
  if (capture.empty()) {
    backend = MakeHidapiBackend();
  } else {
    StatusOr<std::unique_ptr<CaptureHidBackend>> c = OpenCaptureHidBackend(capture);
    if (!c.ok()) return ReportError(c.status().message());
    backend = std::move(*c);
  }
  nlohmann::json out = {{"backend", backend->name()}, {"devices", nlohmann::json::array()}};
  for (uint16_t vid : {0x0bb4, 0x28de}) {
    StatusOr<std::vector<HidDeviceInfo>> found = backend->Enumerate(vid, 0);
    if (!found.ok()) return ReportError(found.status().message());
    for (const HidDeviceInfo& d : *found) {
      char id[16];
      std::snprintf(id, sizeof(id), "%04x:%04x", d.vendor_id, d.product_id);
      out["devices"].push_back({{"id", id},
                                {"interface", d.interface_number},
                                {"path", d.path},
                                {"serial", d.serial},
                                {"manufacturer", d.manufacturer},
                                {"product", d.product}});
    }
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %zu VR HID interfaces\n", backend->name().c_str(), out["devices"].size());
  for (const auto& d : out["devices"]) {
    std::printf("  %s interface %d  %s  %s %s %s\n", d["id"].get<std::string>().c_str(),
                d["interface"].get<int>(), d["path"].get<std::string>().c_str(),
                d["manufacturer"].get<std::string>().c_str(),
                d["product"].get<std::string>().c_str(), d["serial"].get<std::string>().c_str());
  }
  if (out["devices"].empty() && capture.empty()) {
    std::printf("  (none: plugged in? readable? see scripts/install-udev-rules)\n");
  }
  return 0;
}

// Runs the IMU driver on every Vive IMU interface of `backend` until each is lost or the time is
// up (or, `stop_when_idle`, 1 s after the last data: a replay); with `raw_out`, logs the raw
// traffic. Returns per device: model, reports, samples, rate,
// |acc| at rest (median of the quieter half by gyro), lost.
StatusOr<nlohmann::json> RunImuDrivers(HidBackend* backend, double seconds,
                                       const std::string& raw_out, bool stop_when_idle) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> imus, FindViveImuInterfaces(backend));
  if (imus.empty()) return Status::NotFound(backend->name() + ": no Vive IMU interfaces");
  std::unique_ptr<RawLogWriter> log;
  if (!raw_out.empty()) {
    VRG_ASSIGN_OR_RETURN(log, RawLogWriter::Create(raw_out, RawLogHeaderJson(imus)));
  }
  std::vector<std::unique_ptr<ViveImuDevice>> devices;
  for (size_t i = 0; i < imus.size(); ++i) {
    ViveImuDeviceOptions o;
    o.ring_slots = 1 << 16;
    o.raw_log = log.get();
    o.raw_stream = static_cast<uint16_t>(i);
    VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViveImuDevice> d,
                         ViveImuDevice::Open(backend, imus[i], o));
    devices.push_back(std::move(d));
  }
  std::vector<std::vector<ViveImuReading>> readings(devices.size());
  const int64_t end = MonotonicNowNs() + static_cast<int64_t>(seconds * 1e9);
  int64_t idle_since = MonotonicNowNs();
  while (MonotonicNowNs() < end) {
    bool any = false, all_lost = true;
    for (size_t i = 0; i < devices.size(); ++i) {
      const size_t before = readings[i].size();
      VRG_RETURN_IF_ERROR(devices[i]->Poll(&readings[i]));
      any |= readings[i].size() > before;
      all_lost &= devices[i]->lost();
    }
    if (all_lost) break;
    if (any) idle_since = MonotonicNowNs();
    // A replayed capture ends: stop after 1 s without data (live devices keep streaming).
    if (stop_when_idle && MonotonicNowNs() - idle_since > 1'000'000'000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < devices.size(); ++i) {
    VRG_RETURN_IF_ERROR(devices[i]->Poll(&readings[i]));
    const std::vector<ViveImuReading>& r = readings[i];
    const ImuStreamStats stats = SummarizeImuReadings(r);
    out.push_back({{"path", imus[i].path},
                   {"model_number", devices[i]->config().model_number},
                   {"serial", devices[i]->config().serial},
                   {"config_json_bytes", devices[i]->config_json().size()},
                   {"accel_range_g", devices[i]->accel_range_g()},
                   {"range_source", devices[i]->range_source()},
                   {"imu_reports", devices[i]->reports()},
                   {"imu_samples", r.size()},
                   {"sample_rate_hz", stats.sample_rate_hz},
                   {"sequence_gaps", devices[i]->lost_samples()},
                   {"ring_overflow", devices[i]->ring_overflow()},
                   {"accel_rest_mps2_median", stats.accel_rest_mps2_median},
                   {"lost", devices[i]->lost_reason()}});
  }
  devices.clear();  // readers joined before the log closes
  if (log) VRG_RETURN_IF_ERROR(log->Close());
  return out;
}

int PrintImuRun(const StatusOr<nlohmann::json>& r, const std::string& what, bool json) {
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    std::cout << nlohmann::json{{"source", what}, {"devices", *r}}.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %zu IMU devices\n", what.c_str(), r->size());
  for (const auto& d : *r) {
    std::printf(
        "  %s \"%s\" %s: %lld reports, %lld samples at %.1f Hz, |acc| at rest %.3f m/s^2 "
        "(+-%g g, %s)%s\n",
        d["path"].get<std::string>().c_str(), d["model_number"].get<std::string>().c_str(),
        d["serial"].get<std::string>().c_str(),
        static_cast<long long>(d["imu_reports"].get<int64_t>()),
        static_cast<long long>(d["imu_samples"].get<int64_t>()), d["sample_rate_hz"].get<double>(),
        d["accel_rest_mps2_median"].get<double>(), d["accel_range_g"].get<double>(),
        d["range_source"].get<std::string>().c_str(),
        d["lost"].get<std::string>().empty() ? ""
                                             : (", lost: " + d["lost"].get<std::string>()).c_str());
  }
  return 0;
}

int RunCapture(const std::string& out, const std::string& from_pcap, double seconds, bool json) {
  std::unique_ptr<HidBackend> backend;
  if (from_pcap.empty()) {
    backend = MakeHidapiBackend();
  } else {
    StatusOr<UsbCapture> c = ReadUsbmonPcap(from_pcap);
    if (!c.ok()) return ReportError(c.status().message());
    StatusOr<std::vector<CaptureDeviceId>> ids = ReadUsbdevs(from_pcap + ".usbdevs");
    if (!ids.ok()) return ReportError(ids.status().message());
    backend = std::make_unique<CaptureHidBackend>(*std::move(c), *ids);
  }
  return PrintImuRun(RunImuDrivers(backend.get(), seconds, out, !from_pcap.empty()),
                     "capture -> " + out, json);
}

int RunReplayRaw(const std::string& file, bool json) {
  // HID devices' reports go through the drivers; pose-bridge datagrams through the bridge filter.
  StatusOr<RawLog> log = ReadRawLog(file);
  if (!log.ok()) return ReportError(log.status().message());
  StatusOr<std::unique_ptr<RawLogHidBackend>> b = RawLogHidBackend::Load(file);
  if (!b.ok()) return ReportError(b.status().message());
  const BridgeLogSummary bridge = SummarizeBridgeLog(log->records);
  // A log without HID devices (a bridge session's) has no IMU to run; any other must have one.
  StatusOr<nlohmann::json> imu = nlohmann::json::array();
  if (!(*b)->Enumerate(0, 0).value().empty()) {
    imu = RunImuDrivers(b->get(), 1e9, "", true);
  }
  if (!imu.ok()) return ReportError(imu.status().message());
  const BridgeStats& s = bridge.stats;
  const nlohmann::json bridge_json = {{"datagrams", s.datagrams},
                                      {"accepted", s.accepted},
                                      {"garbage", s.garbage},
                                      {"duplicates", s.duplicates},
                                      {"reordered", s.reordered},
                                      {"lost", s.lost},
                                      {"restarts", s.restarts},
                                      {"pose_messages", bridge.pose_messages},
                                      {"hand_messages", bridge.hand_messages},
                                      {"glove_messages", bridge.glove_messages},
                                      {"info_messages", bridge.info_messages},
                                      {"duration_s", bridge.duration_s}};
  if (json) {
    // Records per stream and kind (e.g. a headset's lightcap interface, logged but not parsed).
    std::map<uint16_t, std::map<std::string, int64_t>> streams;
    for (const RawRecord& rec : log->records) {
      const char* kind = rec.kind == RawKind::kInputReport      ? "input_reports"
                         : rec.kind == RawKind::kFeatureReply   ? "feature_replies"
                         : rec.kind == RawKind::kDeviceLost     ? "device_lost"
                         : rec.kind == RawKind::kBridgeDatagram ? "bridge_datagrams"
                                                                : "other";
      ++streams[rec.stream][kind];
    }
    nlohmann::json per_stream = nlohmann::json::array();
    for (const auto& [id, counts] : streams) {
      nlohmann::json j = counts;
      j["stream"] = id;
      per_stream.push_back(j);
    }
    nlohmann::json out = {{"source", file},
                          {"records", log->records.size()},
                          {"truncated", log->truncated},
                          {"streams", per_stream},
                          {"devices", *imu}};
    if (s.datagrams > 0) out["bridge"] = bridge_json;
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %zu records%s\n", file.c_str(), log->records.size(),
              log->truncated.empty() ? "" : (" (stopped at " + log->truncated + ")").c_str());
  if (s.datagrams > 0) {
    std::printf(
        "  pose bridge: %lld datagrams over %.1f s: %lld hand, %lld glove, %lld pose, %lld "
        "stream-info messages; %lld garbage, %lld duplicates, %lld reordered, %lld lost, %lld "
        "restarts\n",
        static_cast<long long>(s.datagrams), bridge.duration_s,
        static_cast<long long>(bridge.hand_messages), static_cast<long long>(bridge.glove_messages),
        static_cast<long long>(bridge.pose_messages), static_cast<long long>(bridge.info_messages),
        static_cast<long long>(s.garbage), static_cast<long long>(s.duplicates),
        static_cast<long long>(s.reordered), static_cast<long long>(s.lost),
        static_cast<long long>(s.restarts));
  }
  if (imu->empty()) return 0;
  return PrintImuRun(imu, file, false);
}

int RunReplayPcap(const std::string& file, bool json) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(file);
  if (!c.ok()) return ReportError(c.status().message());
  nlohmann::json out = {{"file", file}, {"devices", nlohmann::json::array()}};
  for (const ViveDeviceSummary& d : SummarizeViveCapture(*c)) {
    nlohmann::json j = {{"bus", d.bus},
                        {"device", d.device},
                        {"imu_endpoint", d.imu_endpoint},
                        {"imu_reports", d.imu_reports},
                        {"imu_samples", d.imu_samples},
                        {"sample_rate_hz", d.sample_rate_hz},
                        {"mean_rate_hz", d.mean_rate_hz},
                        {"time_gaps", d.time_gaps},
                        {"time_gap_samples", d.time_gap_samples},
                        {"sequence_gaps", d.sequence_gaps},
                        {"duplicate_reports", d.duplicate_reports},
                        {"accel_range_g", d.accel_range_g},
                        {"accel_range_source", d.accel_range_source},
                        {"accel_rest_mps2_median", d.accel_rest_mps2_median},
                        {"config_chunks", d.config_chunks},
                        {"config_compressed_bytes", d.config_compressed_bytes},
                        {"config_json_bytes", d.config_json_bytes},
                        {"model_number", d.config ? d.config->model_number : ""},
                        {"serial", d.config ? d.config->serial : ""},
                        {"device_class", d.config ? d.config->device_class : ""},
                        {"photodiodes", d.config ? d.config->photodiodes : 0}};
    if (!d.config_error.empty()) j["config_error"] = d.config_error;
    out["devices"].push_back(j);
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %zu USB devices with IMU or configuration traffic\n", file.c_str(),
              out["devices"].size());
  for (const auto& d : out["devices"]) {
    std::printf("  bus %d device %d", d["bus"].get<int>(), d["device"].get<int>());
    if (!d["model_number"].get<std::string>().empty()) {
      std::printf(" \"%s\" %s (%s, %d photodiodes)", d["model_number"].get<std::string>().c_str(),
                  d["serial"].get<std::string>().c_str(),
                  d["device_class"].get<std::string>().c_str(), d["photodiodes"].get<int>());
    }
    std::printf("\n");
    if (d["config_chunks"].get<int>() > 0) {
      std::printf("    config: %d chunks, %zu B compressed -> %zu B JSON%s\n",
                  d["config_chunks"].get<int>(), d["config_compressed_bytes"].get<size_t>(),
                  d["config_json_bytes"].get<size_t>(),
                  d.contains("config_error")
                      ? (" (" + d["config_error"].get<std::string>() + ")").c_str()
                      : "");
    }
    if (d["imu_endpoint"].get<int>() >= 0) {
      std::printf(
          "    IMU on endpoint 0x%02x: %lld reports, %lld samples at %.1f Hz (mean %.1f), "
          "%lld lost by sequence, %lld time gaps (%lld samples); "
          "|acc| at rest %.3f m/s^2 at +-%g g (%s)\n",
          d["imu_endpoint"].get<int>(), static_cast<long long>(d["imu_reports"].get<int64_t>()),
          static_cast<long long>(d["imu_samples"].get<int64_t>()),
          d["sample_rate_hz"].get<double>(), d["mean_rate_hz"].get<double>(),
          static_cast<long long>(d["sequence_gaps"].get<int64_t>()),
          static_cast<long long>(d["time_gaps"].get<int64_t>()),
          static_cast<long long>(d["time_gap_samples"].get<int64_t>()),
          d["accel_rest_mps2_median"].get<double>(), d["accel_range_g"].get<double>(),
          d["accel_range_source"].get<std::string>().c_str());
    }
  }
  return 0;
}

// The reference sender's streams: the headset and both hands of a recording (26-joint hands, or
// with --gloves gloves on streams 1 and 2 and their wrist trackers on 3 and 4).
constexpr uint16_t kHeadsetStream = 0, kLeftStream = 1, kRightStream = 2, kLeftWristStream = 3,
                   kRightWristStream = 4;

struct BridgeSendArgs {
  std::string recording;
  std::string to = "udp://127.0.0.1:7788";
  double speed = 1;  // 0: as fast as possible
  bool no_headset = false;
  bool gloves = false;
  double hand_rate_hz = 90;  // held hands and headset are repeated this often (wall time)
  bool json = false;
};

Status SendStreamInfo(BridgeSender* s, int64_t now_ns, bool gloves) {
  std::vector<std::pair<uint16_t, BridgeStreamInfo>> streams = {
      {kHeadsetStream, {BridgeRole::kHeadset, "replay-headset"}},
      {kLeftStream, {BridgeRole::kLeftHand, gloves ? "replay-left-glove" : "replay-left"}},
      {kRightStream, {BridgeRole::kRightHand, gloves ? "replay-right-glove" : "replay-right"}}};
  if (gloves) {
    streams.push_back({kLeftWristStream, {BridgeRole::kLeftWrist, "replay-left-wrist"}});
    streams.push_back({kRightWristStream, {BridgeRole::kRightWrist, "replay-right-wrist"}});
  }
  for (const auto& [id, info] : streams) {
    BridgePacket p;
    p.type = BridgeMessage::kStreamInfo;
    p.stream = id;
    p.sender_time_ns = now_ns;
    p.info = info;
    VRG_RETURN_IF_ERROR(s->Send(p));
  }
  return Status::Ok();
}

int RunBridgeSend(const BridgeSendArgs& a) {
  std::string host;
  uint16_t port = 0;
  if (const Status st = ParseUdpAddress(a.to, &host, &port); !st.ok()) {
    return ReportError("--to " + st.message());
  }
  StatusOr<std::unique_ptr<RecordingReader>> r = RecordingReader::Open(a.recording);
  if (!r.ok()) return ReportError(r.status().message());
  StatusOr<std::unique_ptr<BridgeSender>> s = BridgeSender::Connect(host, port);
  if (!s.ok()) return ReportError(s.status().message());
  const int64_t wall_start = MonotonicNowNs();
  int64_t first_ns = -1, last_info_ns = -1, hands = 0, poses = 0;
  // Paces a record at recording time t (ns); returns its stamp on the sender's clock: when it is
  // due (the sample is "taken" then, so a sender that fell behind sends true times late), or the
  // send time with --speed 0.
  auto pace = [&](int64_t t) {
    if (first_ns < 0) first_ns = t;
    if (a.speed > 0) {
      const int64_t due = wall_start + static_cast<int64_t>((t - first_ns) / a.speed);
      const int64_t wait = due - MonotonicNowNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
      return due;
    }
    return MonotonicNowNs();
  };
  // The hands of one input record, stamped `now` (sender clock) at recording time `t`.
  auto send_hands = [&](const InputRecord& in, int64_t now, int64_t t) -> Status {
    BridgePacket p;
    p.sender_time_ns = now;
    p.source_time = static_cast<uint64_t>(t);
    for (int h = 0; h < 2; ++h) {
      if (a.gloves) {
        // A glove per hand (finger bones fitted to the recorded fingertips) and its wrist tracker.
        const HandSide side = static_cast<HandSide>(h);
        p.type = BridgeMessage::kPose;
        p.stream = h == 0 ? kLeftWristStream : kRightWristStream;
        p.pose = BridgePose{};
        p.pose.world_from_device = in.hands[h].world_from_wrist;
        p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked |
                       kBridgeOrientationTracked;
        VRG_RETURN_IF_ERROR(s->get()->Send(p));
        p.type = BridgeMessage::kGlove;
        p.stream = h == 0 ? kLeftStream : kRightStream;
        p.glove = GloveFromHand(side, in.hands[h]);
      } else {
        p.type = BridgeMessage::kHand;
        p.stream = h == 0 ? kLeftStream : kRightStream;
        p.hand_side = static_cast<HandSide>(h);
        p.hand = in.hands[h];
      }
      VRG_RETURN_IF_ERROR(s->get()->Send(p));
      ++hands;
    }
    return Status::Ok();
  };
  // The headset pose of one frame record, stamped `now` at recording time `t`.
  auto send_headset = [&](const HeadsetPose& headset, int64_t now, int64_t t) -> Status {
    BridgePacket p;
    p.sender_time_ns = now;
    p.source_time = static_cast<uint64_t>(t);
    p.type = BridgeMessage::kPose;
    p.stream = kHeadsetStream;
    p.pose.world_from_device = headset.world_from_head;
    p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked |
                   kBridgeOrientationTracked;
    VRG_RETURN_IF_ERROR((*s)->Send(p));
    ++poses;
    return Status::Ok();
  };
  // A recording logs the hands only when they change and the headset once a frame; a tracking
  // system streams them at its rate whether they move or not. So held hands and headset go out
  // again every 1/hand_rate_hz of wall time until the next record (else a receiver would take a
  // still hand for a lost one). Unpaced (--speed 0) there is no wall rate to keep: no repeats.
  const int64_t repeat_ns =
      a.speed > 0 ? std::max<int64_t>(1, static_cast<int64_t>(1e9 / a.hand_rate_hz * a.speed)) : 0;
  std::optional<InputRecord> held;
  std::optional<HeadsetPose> held_headset;
  int64_t held_t = 0, held_headset_t = 0;
  const Status st = (*r)->ForEach([&](const InputRecord* in, const FrameRecord* f) -> Status {
    const int64_t t = in ? in->time_ns : f->time_ns;
    // Repeats due before this record, in time order across the two streams.
    while (repeat_ns > 0) {
      const int64_t hand_due = held ? held_t + repeat_ns : std::numeric_limits<int64_t>::max();
      const int64_t head_due =
          held_headset ? held_headset_t + repeat_ns : std::numeric_limits<int64_t>::max();
      const int64_t due = std::min(hand_due, head_due);
      if (due >= t) break;
      if (hand_due <= head_due) {
        held_t = due;
        VRG_RETURN_IF_ERROR(send_hands(*held, pace(due), due));
      } else {
        held_headset_t = due;
        VRG_RETURN_IF_ERROR(send_headset(*held_headset, pace(due), due));
      }
    }
    const int64_t now = pace(t);
    if (last_info_ns < 0 || now - last_info_ns > 1'000'000'000) {
      VRG_RETURN_IF_ERROR(SendStreamInfo(s->get(), now, a.gloves));
      last_info_ns = now;
    }
    if (in) {
      VRG_RETURN_IF_ERROR(send_hands(*in, now, t));
      held = *in;
      held_t = t;
    } else if (f->headset.valid && !a.no_headset) {
      VRG_RETURN_IF_ERROR(send_headset(f->headset, now, t));
      held_headset = f->headset;
      held_headset_t = t;
    } else if (!f->headset.valid) {
      held_headset.reset();  // the recorded headset was lost: so is the stream
    }
    return Status::Ok();
  });
  if (!st.ok()) return ReportError(st.message());
  const double wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
  nlohmann::json j = {{"recording", a.recording}, {"to", host + ":" + std::to_string(port)},
                      {"hand_packets", hands},    {"pose_packets", poses},
                      {"wall_s", wall_s},         {"speed", a.speed}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("bridge-send: %lld hand and %lld headset packets to %s:%u in %.1f s\n",
                static_cast<long long>(hands), static_cast<long long>(poses), host.c_str(), port,
                wall_s);
  }
  return 0;
}

struct BridgeListenArgs {
  std::string on = "udp://127.0.0.1:7788";
  double seconds = 10;
  bool json = false;
};

int RunBridgeListen(const BridgeListenArgs& a) {
  BridgeReceiverOptions o;
  if (const Status st = ParseUdpAddress(a.on, &o.host, &o.port); !st.ok()) {
    return ReportError("--on " + st.message());
  }
  StatusOr<std::unique_ptr<BridgeReceiver>> r = BridgeReceiver::Start(o);
  if (!r.ok()) return ReportError(r.status().message());
  if (!a.json) {
    std::fprintf(stderr, "bridge-listen: on %s:%u for %.1f s\n", o.host.c_str(), (*r)->port(),
                 a.seconds);
  }
  struct Stream {
    std::string role, name;
    std::map<std::string, int64_t> packets;
    int64_t first_ns = -1, last_ns = -1;
  };
  std::map<uint16_t, Stream> streams;
  const int64_t end = MonotonicNowNs() + static_cast<int64_t>(a.seconds * 1e9);
  BridgeSample sample;
  while (MonotonicNowNs() < end) {
    bool any = false;
    while ((*r)->Pop(&sample)) {
      any = true;
      Stream& s = streams[sample.packet.stream];
      ++s.packets[BridgeMessageName(sample.packet.type)];
      if (sample.packet.type == BridgeMessage::kStreamInfo) {
        s.role = BridgeRoleName(sample.packet.info.role);
        s.name = sample.packet.info.name;
        continue;
      }
      if (s.first_ns < 0) s.first_ns = sample.host_time_ns;
      s.last_ns = sample.host_time_ns;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const BridgeStats st = (*r)->stats();
  nlohmann::json j = {{"port", (*r)->port()},
                      {"datagrams", st.datagrams},
                      {"accepted", st.accepted},
                      {"garbage", st.garbage},
                      {"duplicates", st.duplicates},
                      {"reordered", st.reordered},
                      {"lost", st.lost},
                      {"restarts", st.restarts},
                      {"ring_overflow", st.ring_overflow},
                      {"last_error", (*r)->last_error()},
                      {"streams", nlohmann::json::array()}};
  for (const auto& [id, s] : streams) {
    int64_t samples = 0;
    for (const auto& [type, n] : s.packets) samples += type == "stream_info" ? 0 : n;
    const double span = s.last_ns > s.first_ns ? (s.last_ns - s.first_ns) * 1e-9 : 0;
    j["streams"].push_back({{"stream", id},
                            {"role", s.role},
                            {"name", s.name},
                            {"packets", s.packets},
                            {"rate_hz", span > 0 ? (samples - 1) / span : 0}});
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf(
      "bridge-listen: %lld datagrams, %lld accepted, %lld garbage, %lld duplicates, %lld "
      "reordered, %lld lost, %lld ring overflow\n",
      static_cast<long long>(st.datagrams), static_cast<long long>(st.accepted),
      static_cast<long long>(st.garbage), static_cast<long long>(st.duplicates),
      static_cast<long long>(st.reordered), static_cast<long long>(st.lost),
      static_cast<long long>(st.ring_overflow));
  for (const auto& s : j["streams"]) {
    std::printf("  stream %d %s %s: %s, %.1f Hz\n", s["stream"].get<int>(),
                s["role"].get<std::string>().c_str(), s["name"].get<std::string>().c_str(),
                s["packets"].dump().c_str(), s["rate_hz"].get<double>());
  }
  return 0;
}

}  // namespace

void AddDevicesCommands(CLI::App* app, int* exit_code) {
  CLI::App* d = app->add_subcommand(
      "devices", "Device input: capture import, report decoding, the pose bridge");
  d->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* p = d->add_subcommand(
      "pcap",
      "Summarise a Linux usbmon capture (.pcap or .pcap.gz): interrupt-IN streams by report id, "
      "and Vive IMU streams (report 0x20) decoded: samples, rate, losses");
  p->add_option("file", *file, "usbmon capture")->required()->check(CLI::ExistingFile);
  p->add_flag("--json", *json, "Machine-readable output");
  p->callback([file, json, exit_code] { *exit_code = RunPcap(*file, *json); });

  auto list_capture = std::make_shared<std::string>();
  auto list_json = std::make_shared<bool>(false);
  CLI::App* ls = d->add_subcommand(
      "list",
      "List VR HID interfaces (HTC 0bb4, Valve 28de) through hidapi, or those of a capture");
  ls->add_option("--capture", *list_capture,
                 "List the devices of a usbmon capture instead (with its .usbdevs file)")
      ->check(CLI::ExistingFile);
  ls->add_flag("--json", *list_json, "Machine-readable output");
  ls->callback(
      [list_capture, list_json, exit_code] { *exit_code = RunList(*list_capture, *list_json); });

  auto replay_pcap = std::make_shared<std::string>();
  auto replay_json = std::make_shared<bool>(false);
  CLI::App* rp = d->add_subcommand(
      "replay",
      "Replay raw device traffic through the drivers' parsers and summarise each device: IMU "
      "reports, samples, rate, sequence gaps, |acc| at rest, IMU range, configuration (model, "
      "serial, JSON size)");
  auto replay_raw = std::make_shared<std::string>();
  rp->add_option("--pcap", *replay_pcap, "A Linux usbmon capture (.pcap or .pcap.gz)")
      ->check(CLI::ExistingFile);
  rp->add_option("--raw", *replay_raw,
                 "A raw device log (.vrgraw, from `devices capture`): replayed through the IMU "
                 "driver")
      ->check(CLI::ExistingFile);
  rp->add_flag("--json", *replay_json,
               "Machine-readable: per device imu_reports, imu_samples, sample_rate_hz, "
               "sequence_gaps, accel_rest_mps2_median, accel_range_g, config_json_bytes, "
               "model_number, ...");
  rp->callback([replay_pcap, replay_raw, replay_json, exit_code] {
    if (replay_pcap->empty() == replay_raw->empty()) {
      *exit_code = ReportError("devices replay: give exactly one of --pcap FILE or --raw FILE");
      return;
    }
    *exit_code = replay_raw->empty() ? RunReplayPcap(*replay_pcap, *replay_json)
                                     : RunReplayRaw(*replay_raw, *replay_json);
  });

  auto cap_out = std::make_shared<std::string>();
  auto cap_pcap = std::make_shared<std::string>();
  auto cap_seconds = std::make_shared<double>(10);
  auto cap_json = std::make_shared<bool>(false);
  CLI::App* cp = d->add_subcommand(
      "capture",
      "Run the IMU driver on every Vive-family IMU (hidapi, or a usbmon capture with "
      "--from-pcap) and log the raw traffic to a .vrgraw file for bit-exact replay");
  cp->add_option("--out,-o", *cap_out, "Raw device log to create (.vrgraw)")->required();
  cp->add_option("--from-pcap", *cap_pcap,
                 "Drive the devices of a usbmon capture (and its .usbdevs) instead of hardware")
      ->check(CLI::ExistingFile);
  cp->add_option("--seconds", *cap_seconds, "How long to capture live devices")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  cp->add_flag("--json", *cap_json, "Machine-readable summary");
  cp->callback([cap_out, cap_pcap, cap_seconds, cap_json, exit_code] {
    *exit_code = RunCapture(*cap_out, *cap_pcap, *cap_seconds, *cap_json);
  });

  auto send = std::make_shared<BridgeSendArgs>();
  CLI::App* bs = d->add_subcommand(
      "bridge-send",
      "Reference pose-bridge sender (schemas/BRIDGE.md): replays a recording's hands (26 joints) "
      "and headset over UDP at their recorded times");
  bs->add_option("recording", send->recording, "Recording (.vrgrec)")
      ->required()
      ->check(CLI::ExistingFile);
  bs->add_option("--to", send->to, "Receiver address")->capture_default_str();
  bs->add_option("--speed", send->speed, "Playback speed (1 = recorded time; 0 = no pacing)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  bs->add_flag("--no-headset", send->no_headset,
               "Send the hands only (the receiver then has no 6-DoF headset: e.g. vive+bridge "
               "takes the headset's orientation from its IMU)");
  bs->add_option("--hand-rate", send->hand_rate_hz,
                 "Hands and headset are sent at least this often (Hz of wall time): held ones "
                 "are repeated until the recording's next change, as a tracking system streams "
                 "them (not with --speed 0)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  bs->add_flag("--gloves", send->gloves,
               "Send each hand as a data glove (15 finger bones fitted to the recorded fingertips) "
               "plus a wrist tracker, as a glove + tracker rig's sender would");
  bs->add_flag("--json", send->json, "Machine-readable summary");
  bs->callback([send, exit_code] { *exit_code = RunBridgeSend(*send); });

  auto listen = std::make_shared<BridgeListenArgs>();
  CLI::App* bl = d->add_subcommand(
      "bridge-listen",
      "Receive pose-bridge packets for a while and summarise them: per stream role, name, "
      "packets and rate; loss, reordering, duplicates, garbage, ring overflow");
  bl->add_option("--on", listen->on, "Address to listen on (port 0: any free port)")
      ->capture_default_str();
  bl->add_option("--seconds", listen->seconds, "How long to listen")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  bl->add_flag("--json", listen->json,
               "Machine-readable: datagrams, accepted, garbage, duplicates, reordered, lost, "
               "restarts, ring_overflow, streams");
  bl->callback([listen, exit_code] { *exit_code = RunBridgeListen(*listen); });
}

}  // namespace vrg
