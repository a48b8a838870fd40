// `vrgarment devices pcap`: what a usbmon capture holds, and the Vive IMU streams decoded from it.
// `vrgarment devices bridge-send|bridge-listen`: the pose bridge's reference sender and a receiver
// that summarises what arrives.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <tuple>

#include "apps/commands.h"
#include "core/time.h"
#include "devices/bridge_receiver.h"
#include "devices/fake_hid.h"
#include "devices/hid_backend.h"
#include "devices/usbmon_pcap.h"
#include "devices/vive_capture.h"
#include "devices/vive_imu.h"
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
    StatusOr<UsbCapture> c = ReadUsbmonPcap(capture);
    if (!c.ok()) return ReportError(c.status().message());
    StatusOr<std::vector<CaptureDeviceId>> ids = ReadUsbdevs(capture + ".usbdevs");
    backend = std::make_unique<CaptureHidBackend>(*std::move(c),
                                                  ids.ok() ? *ids : std::vector<CaptureDeviceId>());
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

// The reference sender's streams: the headset and both hands of a recording.
constexpr uint16_t kHeadsetStream = 0, kLeftStream = 1, kRightStream = 2;

struct BridgeSendArgs {
  std::string recording;
  std::string to = "udp://127.0.0.1:7788";
  double speed = 1;  // 0: as fast as possible
  bool json = false;
};

Status SendStreamInfo(BridgeSender* s, int64_t now_ns) {
  const std::pair<uint16_t, BridgeStreamInfo> streams[] = {
      {kHeadsetStream, {BridgeRole::kHeadset, "replay-headset"}},
      {kLeftStream, {BridgeRole::kLeftHand, "replay-left"}},
      {kRightStream, {BridgeRole::kRightHand, "replay-right"}}};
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
  // Paces a record at recording time t (ns) and stamps it with the sender's clock.
  auto pace = [&](int64_t t) {
    if (first_ns < 0) first_ns = t;
    if (a.speed > 0) {
      const int64_t due = wall_start + static_cast<int64_t>((t - first_ns) / a.speed);
      const int64_t wait = due - MonotonicNowNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    return MonotonicNowNs();
  };
  const Status st = (*r)->ForEach([&](const InputRecord* in, const FrameRecord* f) -> Status {
    const int64_t t = in ? in->time_ns : f->time_ns;
    const int64_t now = pace(t);
    if (last_info_ns < 0 || now - last_info_ns > 1'000'000'000) {
      VRG_RETURN_IF_ERROR(SendStreamInfo(s->get(), now));
      last_info_ns = now;
    }
    BridgePacket p;
    p.sender_time_ns = now;
    p.source_time = static_cast<uint64_t>(t);
    if (in) {
      p.type = BridgeMessage::kHand;
      for (int h = 0; h < 2; ++h) {
        p.stream = h == 0 ? kLeftStream : kRightStream;
        p.hand_side = static_cast<HandSide>(h);
        p.hand = in->hands[h];
        VRG_RETURN_IF_ERROR((*s)->Send(p));
        ++hands;
      }
    } else if (f->headset.valid) {
      p.type = BridgeMessage::kPose;
      p.stream = kHeadsetStream;
      p.pose.world_from_device = f->headset.world_from_head;
      p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked |
                     kBridgeOrientationTracked;
      VRG_RETURN_IF_ERROR((*s)->Send(p));
      ++poses;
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
      "devices", "Device input (issue 9): capture import, report decoding, the pose bridge");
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
  rp->add_option("--pcap", *replay_pcap, "A Linux usbmon capture (.pcap or .pcap.gz)")
      ->required()
      ->check(CLI::ExistingFile);
  rp->add_flag("--json", *replay_json,
               "Machine-readable: per device imu_reports, imu_samples, sample_rate_hz, "
               "sequence_gaps, accel_rest_mps2_median, accel_range_g, config_json_bytes, "
               "model_number, ...");
  rp->callback([replay_pcap, replay_json, exit_code] {
    *exit_code = RunReplayPcap(*replay_pcap, *replay_json);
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
