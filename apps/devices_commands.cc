// `vrgarment devices pcap`: what a usbmon capture holds, and the Vive IMU streams decoded from it.
// `vrgarment devices bridge-send|bridge-listen`: the pose bridge's reference sender and a receiver
// that summarises what arrives.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "devices/bridge/bridge_listen.h"
#include "devices/bridge/bridge_receiver.h"
#include "devices/hid/fake_hid.h"
#include "devices/hid/hid_backend.h"
#include "devices/hid/usbmon_pcap.h"
#include "devices/replay/raw_log.h"
#include "devices/vive/imu_driver_run.h"
#include "devices/vive/vive_capture.h"
#include "devices/vive/vive_device.h"
#include "devices/vive/vive_imu.h"
#include "recorder/bridge_send.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

int RunPcap(const std::string& file, bool json) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(file);
  if (!c.ok()) return ReportError(c.status().message());
  nlohmann::json out = {{"file", file},
                        {"link_type", c->link_type},
                        {"packets", c->packets.size()},
                        {"truncated", c->truncated},
                        {"streams", nlohmann::json::array()}};
  for (const UsbStreamSummary& stream : SummarizeUsbStreams(*c)) {
    out["streams"].push_back(stream.ToJson());
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: usbmon link type %u, %zu packets\n", file.c_str(), c->link_type,
              c->packets.size());
  if (!c->truncated.empty())
    std::fprintf(stderr, "vrgarment: warning: %s: %s; the %zu whole packets before it are read\n",
                 file.c_str(), c->truncated.c_str(), c->packets.size());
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
  return PrintImuRun(RunViveImuDrivers(backend.get(), {seconds, out, !from_pcap.empty()}),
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
    imu = RunViveImuDrivers(b->get(), {1e9, "", true});
  }
  if (!imu.ok()) return ReportError(imu.status().message());
  const BridgeStats& s = bridge.stats;
  if (json) {
    nlohmann::json out = {
        {"source", file},          {"records", log->records.size()}, {"truncated", log->truncated},
        {"damaged", log->damaged}, {"streams", log->StreamsJson()},  {"devices", *imu}};
    if (s.datagrams > 0) out["bridge"] = bridge.ToJson();
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %zu records%s\n", file.c_str(), log->records.size(),
              log->DamageSummary().empty() ? "" : (" (" + log->DamageSummary() + ")").c_str());
  if (!log->damaged.empty())
    std::fprintf(stderr, "vrgarment: warning: %s: %s\n", file.c_str(),
                 log->DamageSummary().c_str());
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
  for (const ViveDeviceSummary& d : SummarizeViveCapture(*c)) out["devices"].push_back(d.ToJson());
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

int RunBridgeSend(const BridgeSendOptions& a, bool json) {
  std::string host;
  uint16_t port = 0;
  if (const Status st = ParseUdpAddress(a.to, &host, &port); !st.ok()) {
    return ReportError("--to " + st.message());
  }
  StatusOr<BridgeSendReport> r = SendRecordingOverBridge(a);
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    std::cout << r->ToJson().dump(2) << "\n";
  } else {
    std::printf("bridge-send: %lld hand and %lld headset packets to %s:%u in %.1f s\n",
                static_cast<long long>(r->hand_packets), static_cast<long long>(r->pose_packets),
                host.c_str(), port, r->wall_s);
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
  StatusOr<BridgeListenReport> r = ListenToBridge(o, a.seconds, [&](uint16_t port) {
    if (!a.json) {
      std::fprintf(stderr, "bridge-listen: on %s:%u for %.1f s\n", o.host.c_str(), port, a.seconds);
    }
  });
  if (!r.ok()) return ReportError(r.status().message());
  const BridgeStats& st = r->stats;
  const nlohmann::json j = r->ToJson();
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

// `devices pcap`.
void AddDevicesPcapCommand(CLI::App* d, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* p = d->add_subcommand(
      "pcap",
      "Summarise a Linux usbmon capture (.pcap or .pcap.gz): interrupt-IN streams by report id, "
      "and Vive IMU streams (report 0x20) decoded: samples, rate, losses");
  p->add_option("file", *file, "usbmon capture")->required()->check(CLI::ExistingFile);
  p->add_flag("--json", *json, "Machine-readable output");
  p->callback([file, json, exit_code] { *exit_code = RunPcap(*file, *json); });
}

// `devices list`.
void AddDevicesListCommand(CLI::App* d, int* exit_code) {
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
}

// `devices replay`.
void AddDevicesReplayCommand(CLI::App* d, int* exit_code) {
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
}

// `devices capture`.
void AddDevicesCaptureCommand(CLI::App* d, int* exit_code) {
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
}

// `devices bridge-send`.
void AddDevicesBridgeSendCommand(CLI::App* d, int* exit_code) {
  auto send = std::make_shared<BridgeSendOptions>();
  auto send_json = std::make_shared<bool>(false);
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
  bs->add_flag("--json", *send_json, "Machine-readable summary");
  bs->callback([send, send_json, exit_code] { *exit_code = RunBridgeSend(*send, *send_json); });
}

// `devices bridge-listen`.
void AddDevicesBridgeListenCommand(CLI::App* d, int* exit_code) {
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

}  // namespace

void AddDevicesCommands(CLI::App* app, int* exit_code) {
  CLI::App* d = app->add_subcommand(
      "devices", "Device input: capture import, report decoding, the pose bridge");
  d->require_subcommand(1);
  AddDevicesPcapCommand(d, exit_code);
  AddDevicesListCommand(d, exit_code);
  AddDevicesReplayCommand(d, exit_code);
  AddDevicesCaptureCommand(d, exit_code);
  AddDevicesBridgeSendCommand(d, exit_code);
  AddDevicesBridgeListenCommand(d, exit_code);
}

}  // namespace vrg
