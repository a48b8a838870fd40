#include "devices/hid/fake_hid.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/build_info.h"

namespace vrg {

class CaptureHidDevice final : public HidDevice {
 public:
  CaptureHidDevice(CaptureHidBackend* backend, std::string path, std::deque<std::string> reports,
                   std::map<uint8_t, std::deque<std::string>> features, int64_t unplug_after)
      : backend_(backend),
        path_(std::move(path)),
        reports_(std::move(reports)),
        features_(std::move(features)),
        unplug_after_(unplug_after) {}
  StatusOr<std::string> Read(int timeout_ms) override {
    if (unplug_after_ >= 0 && delivered_ >= unplug_after_) {
      return Status::IoError(path_ + ": read failed: No such device (unplugged)");
    }
    if (reports_.empty()) {  // the capture is over: timeouts from now on
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return std::string();
    }
    std::string r = std::move(reports_.front());
    reports_.pop_front();
    ++delivered_;
    return r;
  }
  StatusOr<std::string> GetFeature(uint8_t id, size_t max_bytes) override {
    {
      std::lock_guard<std::mutex> lock(backend_->mutex_);
      char buf[16];
      std::snprintf(buf, sizeof(buf), ":0x%02x", id);
      backend_->feature_requests_.push_back(path_ + buf);
    }
    std::deque<std::string>& q = features_[id];
    if (q.empty()) {
      return Status::IoError(path_ + ": feature report " + std::to_string(id) +
                             " failed: Broken pipe (not in the capture)");
    }
    std::string r = std::move(q.front());
    q.pop_front();
    if (r.size() > max_bytes + 1) r.resize(max_bytes + 1);
    return r;
  }

 private:
  CaptureHidBackend* backend_;
  std::string path_;
  std::deque<std::string> reports_;
  std::map<uint8_t, std::deque<std::string>> features_;
  int64_t unplug_after_;
  int64_t delivered_ = 0;
};

CaptureHidBackend::CaptureHidBackend(UsbCapture capture, std::vector<CaptureDeviceId> ids)
    : capture_(std::move(capture)), ids_(std::move(ids)) {}

StatusOr<std::vector<HidDeviceInfo>> CaptureHidBackend::Enumerate(uint16_t vid, uint16_t pid) {
  std::set<std::tuple<int, int, int>> endpoints;
  for (const UsbPacket& p : capture_.packets) {
    if (p.event == 'C' && p.transfer == 1 && (p.endpoint & 0x80) && p.status == 0 &&
        !p.data.empty()) {
      endpoints.insert({p.bus, p.device, p.endpoint});
    }
  }
  std::vector<HidDeviceInfo> out;
  for (const auto& [bus, dev, ep] : endpoints) {
    HidDeviceInfo d;
    for (const CaptureDeviceId& id : ids_) {
      if (id.bus == bus && id.device == dev) {
        d.vendor_id = id.vendor_id;
        d.product_id = id.product_id;
      }
    }
    if ((vid && d.vendor_id != vid) || (pid && d.product_id != pid)) continue;
    d.path =
        "capture:" + std::to_string(bus) + ":" + std::to_string(dev) + ":" + std::to_string(ep);
    d.interface_number = (ep & 0x7f) - 1;  // Vive devices: EP 0x81 = interface 0, 0x82 = 1
    d.product = "captured device " + std::to_string(dev);
    out.push_back(d);
  }
  return out;
}

StatusOr<std::unique_ptr<HidDevice>> CaptureHidBackend::Open(const std::string& path) {
  int bus = 0, dev = 0, ep = 0;
  if (std::sscanf(path.c_str(), "capture:%d:%d:%d", &bus, &dev, &ep) != 3) {
    return Status::NotFound(path + ": not a capture device path");
  }
  std::deque<std::string> reports;
  std::map<uint8_t, std::deque<std::string>> features;
  for (const UsbPacket& p : capture_.packets) {
    if (p.bus != bus || p.device != dev || p.event != 'C' || p.status != 0 || p.data.empty()) {
      continue;
    }
    if (p.transfer == 1 && p.endpoint == ep) reports.push_back(p.data);
    if (p.transfer == 2) features[static_cast<uint8_t>(p.data[0])].push_back(p.data);
  }
  if (reports.empty()) return Status::NotFound(path + ": no input reports in the capture");
  int64_t unplug = -1;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplug_after_.count(path)) unplug = unplug_after_[path];
  }
  return std::unique_ptr<HidDevice>(
      new CaptureHidDevice(this, path, std::move(reports), std::move(features), unplug));
}

void CaptureHidBackend::UnplugAfter(const std::string& path, int64_t reports) {
  std::lock_guard<std::mutex> lock(mutex_);
  unplug_after_[path] = reports;
}

void CaptureHidBackend::Replug(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  unplug_after_.erase(path);
}

std::vector<std::string> CaptureHidBackend::feature_requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return feature_requests_;
}

StatusOr<std::vector<CaptureDeviceId>> ReadUsbdevs(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound(path + ": cannot open");
  std::vector<CaptureDeviceId> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::istringstream s(line);
    unsigned vid = 0, pid = 0, bus = 0, dev = 0;
    if (!(s >> vid >> pid >> bus >> dev) || vid > 0xffff || pid > 0xffff || dev > 255) {
      return Status::DataLoss(path + ": line " + std::to_string(n) +
                              ": expected \"VID PID BUS DEV NAME\" in decimal");
    }
    out.push_back({static_cast<uint16_t>(vid), static_cast<uint16_t>(pid),
                   static_cast<uint16_t>(bus), static_cast<uint8_t>(dev)});
  }
  return out;
}

}  // namespace vrg

namespace vrg {
namespace {

class RawLogDevice final : public HidDevice {
 public:
  struct Report {
    int64_t host_ns;
    std::string bytes;
  };
  RawLogDevice(std::deque<Report> reports, std::map<uint8_t, std::deque<std::string>> f,
               std::string lost, int64_t lost_ns, std::function<int64_t()> gate, std::string where)
      : where_(std::move(where)),
        reports_(std::move(reports)),
        features_(std::move(f)),
        lost_(std::move(lost)),
        lost_ns_(lost_ns),
        gate_(std::move(gate)) {}
  StatusOr<std::string> Read(int timeout_ms) override {
    const int64_t gate = gate_ ? gate_() : std::numeric_limits<int64_t>::max();
    if (reports_.empty()) {
      if (!lost_.empty() && lost_ns_ <= gate) return Status::IoError(lost_);  // the unplug
      if (!gate_) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return std::string();
    }
    if (reports_.front().host_ns > gate) return std::string();  // not yet read at this time
    std::string r = std::move(reports_.front().bytes);
    reports_.pop_front();
    return r;
  }
  StatusOr<std::string> GetFeature(uint8_t id, size_t max_bytes) override {
    std::deque<std::string>& q = features_[id];
    if (q.empty())
      return Status::IoError(where_ + ": feature report " + std::to_string(id) +
                             " requested, but the log holds no (further) reply to it");
    std::string r = std::move(q.front());
    q.pop_front();
    if (r.size() > max_bytes + 1) r.resize(max_bytes + 1);
    return r;
  }

 private:
  std::string where_;  // "FILE: stream N (records from byte A to B)"
  std::deque<Report> reports_;
  std::map<uint8_t, std::deque<std::string>> features_;
  std::string lost_;
  int64_t lost_ns_;
  std::function<int64_t()> gate_;
};

}  // namespace

std::string RawLogHeaderJson(const std::vector<HidDeviceInfo>& devices, uint16_t first_hid_stream,
                             const std::string& bridge_address, double glove_scale) {
  nlohmann::json j = {{"format", "vrgarment-raw-device-log"},
                      {"format_version", 1},
                      {"software", {{"name", "vrgarment"}, {"version", GetBuildInfo().version}}}};
  j["devices"] = nlohmann::json::array();
  if (!bridge_address.empty()) {
    j["devices"].push_back({{"stream", 0},
                            {"kind", "bridge"},
                            {"address", bridge_address},
                            {"glove_scale", glove_scale}});
  }
  for (size_t i = 0; i < devices.size(); ++i) {
    const HidDeviceInfo& d = devices[i];
    j["devices"].push_back({{"stream", first_hid_stream + i},
                            {"kind", "hid"},
                            {"path", d.path},
                            {"vendor_id", d.vendor_id},
                            {"product_id", d.product_id},
                            {"interface", d.interface_number},
                            {"serial", d.serial},
                            {"manufacturer", d.manufacturer},
                            {"product", d.product}});
  }
  return j.dump();
}

StatusOr<std::unique_ptr<RawLogHidBackend>> RawLogHidBackend::Load(const std::string& path) {
  std::unique_ptr<RawLogHidBackend> b(new RawLogHidBackend());
  b->path_ = path;
  VRG_ASSIGN_OR_RETURN(b->log_, ReadRawLog(path));
  const nlohmann::json j = nlohmann::json::parse(b->log_.header_json, nullptr, false);
  if (j.is_discarded() || !j.contains("devices") || !j["devices"].is_array()) {
    return Status::DataLoss(path + ": header: no \"devices\" list");
  }
  for (const nlohmann::json& d : j["devices"]) {
    if (d.is_object() && d.value("kind", "hid") != "hid") continue;  // e.g. the pose bridge
    HidDeviceInfo info;
    try {
      info.path = "raw:" + std::to_string(d.at("stream").get<int>());
      info.vendor_id = d.at("vendor_id").get<uint16_t>();
      info.product_id = d.at("product_id").get<uint16_t>();
      info.interface_number = d.at("interface").get<int>();
      info.serial = d.value("serial", "");
      info.manufacturer = d.value("manufacturer", "");
      info.product = d.value("product", "");
    } catch (const nlohmann::json::exception& e) {
      return Status::DataLoss(path + ": header: devices: " + e.what());
    }
    b->devices_.push_back({d.at("stream").get<uint16_t>(), info});
  }
  return b;
}

StatusOr<std::vector<HidDeviceInfo>> RawLogHidBackend::Enumerate(uint16_t vid, uint16_t pid) {
  std::vector<HidDeviceInfo> out;
  for (const auto& [stream, d] : devices_) {
    if ((vid && d.vendor_id != vid) || (pid && d.product_id != pid)) continue;
    out.push_back(d);
  }
  return out;
}

StatusOr<std::unique_ptr<HidDevice>> RawLogHidBackend::Open(const std::string& path) {
  int stream = -1;
  if (std::sscanf(path.c_str(), "raw:%d", &stream) != 1) {
    return Status::NotFound(path + ": not a raw-log device path");
  }
  std::deque<RawLogDevice::Report> reports;
  std::map<uint8_t, std::deque<std::string>> features;
  std::string lost;
  int64_t lost_ns = 0;
  uint64_t first = 0, last = 0;
  for (const RawRecord& r : log_.records) {
    if (r.stream != stream || r.bytes.empty()) continue;
    if (first == 0) first = r.offset;
    last = r.offset;
    if (r.kind == RawKind::kInputReport) reports.push_back({r.host_ns, r.bytes});
    if (r.kind == RawKind::kFeatureReply) {
      features[static_cast<uint8_t>(r.bytes[0])].push_back(r.bytes);
    }
    if (r.kind == RawKind::kDeviceLost) {
      // The device ends at its first loss: a reopened one (same stream, after a replug) is
      // another device, with its own clock and init sequence, and is not served here.
      lost = r.bytes;
      lost_ns = r.host_ns;
      break;
    }
  }
  const std::string where = path_ + ": stream " + std::to_string(stream) + " (records from byte " +
                            std::to_string(first) + " to " + std::to_string(last) + ")";
  return std::unique_ptr<HidDevice>(new RawLogDevice(std::move(reports), std::move(features),
                                                     std::move(lost), lost_ns, gate_, where));
}

StatusOr<std::unique_ptr<CaptureHidBackend>> OpenCaptureHidBackend(const std::string& pcap_path) {
  VRG_ASSIGN_OR_RETURN(UsbCapture capture, ReadUsbmonPcap(pcap_path));
  StatusOr<std::vector<CaptureDeviceId>> ids = ReadUsbdevs(pcap_path + ".usbdevs");
  return std::make_unique<CaptureHidBackend>(std::move(capture),
                                             ids.ok() ? *ids : std::vector<CaptureDeviceId>());
}

}  // namespace vrg
