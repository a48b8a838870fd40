#include "devices/open_hand_source.h"

#include <algorithm>
#include <optional>

#include "core/options.h"
#include "devices/bridge/bridge_source.h"
#include "devices/hid/fake_hid.h"
#include "devices/replay/raw_log_source.h"
#include "devices/vive/imu_headset_source.h"
#include "devices/vive/vive_device.h"

namespace vrg {
namespace {

constexpr double kStaleS = 0.25;  // a hand or headset whose newest data is older is dropped

// The headset's IMU among a backend's Vive-family ones: its sensors (28de:2000 Vive, 28de:2300
// Vive Pro) before a watchman dongle's.
HidDeviceInfo HeadsetImu(const std::vector<HidDeviceInfo>& imus) {
  auto rank = [](const HidDeviceInfo& d) {
    return d.product_id == 0x2000 ? 0 : d.product_id == 0x2300 ? 1 : 2;
  };
  return *std::min_element(imus.begin(), imus.end(),
                           [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
}

std::unique_ptr<ImuHeadsetSource> ImuHeadset(std::unique_ptr<HandSource> hands,
                                             std::unique_ptr<ViveImuDevice> imu,
                                             uint16_t product_id, const HandSourceOptions& o,
                                             ImuHeadsetSource::Reopen reopen = nullptr,
                                             HotplugMonitor* hotplug = nullptr) {
  return std::make_unique<ImuHeadsetSource>(std::move(hands), std::move(imu), product_id, o.eye_m,
                                            o.forward, std::move(reopen), hotplug);
}

// The address after the scheme's colon (the whole input without one, which then fails to parse
// with the input named).
Status CheckUdp(const std::string& input) {
  std::string host;
  uint16_t port = 0;
  return ParseUdpAddress(input.substr(input.find(':') + 1), &host, &port);
}

Status CheckFile(const std::string& input) {
  const size_t colon = input.find(':');
  return colon != std::string::npos && colon + 1 < input.size()
             ? Status::Ok()
             : Status::InvalidArgument("no file");
}

// The HID backend of a vive+bridge source, its headset IMU and that device's lightcap interface.
struct ViveHid {
  HidDeviceInfo imu;
  std::optional<HidDeviceInfo> lightcap;
};

StatusOr<ViveHid> FindViveHid(HidBackend* hid) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> imus, FindViveImuInterfaces(hid));
  if (imus.empty()) {
    return Status::NotFound(hid->name() +
                            ": no Vive-family IMU interface (see `vrgarment devices list`; "
                            "without access, install the udev rules: "
                            "scripts/install-udev-rules)");
  }
  ViveHid v;
  v.imu = HeadsetImu(imus);
  // The same device's lightcap interface (1), logged raw for offline lighthouse solving.
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> same,
                       hid->Enumerate(v.imu.vendor_id, v.imu.product_id));
  for (const HidDeviceInfo& d : same) {
    if (d.interface_number == 1 && d.serial == v.imu.serial) {
      v.lightcap = d;
      break;
    }
  }
  return v;
}

// Wraps `s->source` (the bridge) with the headset IMU, reopened by serial when it comes back
// (hotplug arrival, or a retry every 2 s without it), its lightcap logger with it.
Status AddViveHeadset(const ViveHid& v, const HandSourceOptions& o, OpenedHandSource* s) {
  ViveImuDeviceOptions io;
  io.raw_log = s->raw_log.get();
  io.raw_stream = 1;
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViveImuDevice> imu,
                       ViveImuDevice::Open(s->hid.get(), v.imu, io));
  if (v.lightcap) {
    VRG_ASSIGN_OR_RETURN(s->lightcap,
                         RawHidLogger::Open(s->hid.get(), *v.lightcap, s->raw_log.get(), 2));
  }
  StatusOr<std::unique_ptr<HotplugMonitor>> monitor = StartLibusbHotplug(0x28de);
  if (monitor.ok()) {
    s->hotplug = std::move(*monitor);
  } else {
    s->warnings.push_back(monitor.status().message() + "; reconnects by polling instead");
  }
  // The source is destroyed before the lightcap logger: the reopen thread is joined first.
  HidBackend* backend = s->hid.get();
  std::unique_ptr<RawHidLogger>* lightcap_slot = v.lightcap ? &s->lightcap : nullptr;
  const HidDeviceInfo imu_info = v.imu;
  auto reopen = [backend, imu_info, io, lightcap_slot] {
    return ReopenViveHeadset(backend, imu_info, io, lightcap_slot, 2);
  };
  const std::string model = imu->config().model_number;
  auto headset = ImuHeadset(std::move(s->source), std::move(imu), v.imu.product_id, o, reopen,
                            s->hotplug.get());
  if (!headset->axes().known) {
    s->warnings.push_back("no axis fix-up known for \"" + model + "\" (" +
                          std::to_string(v.imu.product_id) +
                          "): the headset's orientation uses the IMU's own axes");
  }
  s->source = std::move(headset);
  return Status::Ok();
}

// bridge: and vive+bridge: a live receiver whose every datagram goes to the raw log; with the
// headset's IMU, its reports too.
StatusOr<std::unique_ptr<OpenedHandSource>> OpenBridge(const std::string& address,
                                                       const HandSourceOptions& o, bool vive) {
  auto s = std::make_unique<OpenedHandSource>();
  s->kind = vive ? "devices" : "bridge";
  std::vector<HidDeviceInfo> logged;  // HID streams 1, 2: the IMU and its lightcap interface
  ViveHid v;
  if (vive) {
    if (o.hid_capture.empty()) {
      s->hid = MakeHidapiBackend();
    } else {
      VRG_ASSIGN_OR_RETURN(s->hid, OpenCaptureHidBackend(o.hid_capture));
    }
    VRG_ASSIGN_OR_RETURN(v, FindViveHid(s->hid.get()));
    logged.push_back(v.imu);
    if (v.lightcap) logged.push_back(*v.lightcap);
  }
  s->raw_log_path = o.raw_log_path;
  VRG_ASSIGN_OR_RETURN(
      s->raw_log,
      RawLogWriter::Create(o.raw_log_path, RawLogHeaderJson(logged, 1, address, o.glove_scale)));
  VRG_ASSIGN_OR_RETURN(s->source,
                       BridgeHandSource::Start(address, kStaleS, s->raw_log.get(), o.glove_scale));
  if (vive) VRG_RETURN_IF_ERROR(AddViveHeadset(v, o, s.get()));
  return s;
}

StatusOr<std::unique_ptr<OpenedHandSource>> OpenBridgeOnly(const std::string& address,
                                                           const HandSourceOptions& o) {
  return OpenBridge(address, o, /*vive=*/false);
}

StatusOr<std::unique_ptr<OpenedHandSource>> OpenViveBridge(const std::string& address,
                                                           const HandSourceOptions& o) {
  return OpenBridge(address, o, /*vive=*/true);
}

// replay: a raw log through the same parsers. A vive+bridge session's headset IMU replays through
// the same driver, without its reader thread: each report once the replay has reached the time it
// was read (deterministic).
StatusOr<std::unique_ptr<OpenedHandSource>> OpenReplay(const std::string& path,
                                                       const HandSourceOptions& o) {
  auto s = std::make_unique<OpenedHandSource>();
  s->kind = "replay";
  s->replayed = true;
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<RawLogHandSource> replay, RawLogHandSource::Open(path));
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<RawLogHidBackend> logged_hid, RawLogHidBackend::Load(path));
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> imus,
                       FindViveImuInterfaces(logged_hid.get()));
  if (imus.empty()) {
    s->source = std::move(replay);  // a bridge-only log: the backend goes
    return s;
  }
  const HidDeviceInfo imu_info = HeadsetImu(imus);
  RawLogHandSource* bridge = replay.get();
  logged_hid->SetGate([bridge] { return bridge->log_time_ns(); });
  ViveImuDeviceOptions io;
  io.reader_thread = false;
  StatusOr<std::unique_ptr<ViveImuDevice>> imu =
      ViveImuDevice::Open(logged_hid.get(), imu_info, io);
  if (!imu.ok()) {
    return Status::DataLoss(path + ": the logged headset IMU (" + imu_info.path +
                            ") does not replay: " + imu.status().message());
  }
  s->source = ImuHeadset(std::move(replay), std::move(*imu), imu_info.product_id, o);
  s->hid = std::move(logged_hid);
  return s;
}

const HandSourceScheme* FindScheme(const std::string& input, std::string* rest) {
  const size_t colon = input.find(':');
  const std::string scheme = colon == std::string::npos ? input : input.substr(0, colon);
  for (const HandSourceScheme& s : HandSourceSchemes()) {
    if (scheme == s.scheme) {
      *rest = colon == std::string::npos ? "" : input.substr(colon + 1);
      return &s;
    }
  }
  return nullptr;
}

}  // namespace

const std::vector<HandSourceScheme>& HandSourceSchemes() {
  static const std::vector<HandSourceScheme> kSchemes = {
      {"bridge", "bridge:udp://HOST:PORT", CheckUdp, OpenBridgeOnly},
      {"vive+bridge", "vive+bridge:udp://HOST:PORT", CheckUdp, OpenViveBridge},
      {"replay", "replay:FILE.vrgraw", CheckFile, OpenReplay},
  };
  return kSchemes;
}

std::string HandSourceUsage() {
  const std::vector<HandSourceScheme>& schemes = HandSourceSchemes();
  std::string usage;
  for (size_t i = 0; i < schemes.size(); ++i) {
    if (i > 0) usage += i + 1 == schemes.size() ? " or " : ", ";
    usage += schemes[i].usage;
  }
  return usage;
}

Status CheckHandSourceInput(const std::string& input) {
  std::string rest;
  const HandSourceScheme* s = FindScheme(input, &rest);
  if (!s) return Status::InvalidArgument("unknown pilot");
  return s->check(input);
}

Status HandSourceOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckHandSourceInput(input));
  return CheckOption(glove_scale >= 0.5 && glove_scale <= 2, "HandSourceOptions.glove_scale",
                     "must be in [0.5, 2]");
}

StatusOr<std::unique_ptr<OpenedHandSource>> OpenHandSource(const HandSourceOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  std::string rest;
  const HandSourceScheme* s = FindScheme(options.input, &rest);
  return s->open(rest, options);
}

// A close error here has nowhere to go: callers that want it call Close() first.
OpenedHandSource::~OpenedHandSource() { (void)Close(); }

Status OpenedHandSource::Close() {
  source.reset();
  lightcap.reset();
  if (!raw_log) return Status::Ok();
  const Status closed = raw_log->Close();
  raw_log.reset();
  return closed;
}

}  // namespace vrg
