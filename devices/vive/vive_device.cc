#include "devices/vive/vive_device.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "core/time.h"

namespace vrg {
namespace {

constexpr double kGravity = 9.80665;
constexpr int kMaxConfigChunks = 512;  // 16 KiB / 62 B per chunk, with room

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

ImuStreamStats SummarizeImuReadings(const std::vector<ViveImuReading>& r) {
  std::vector<double> spacing, gyro, acc;
  for (size_t k = 1; k < r.size(); ++k) {
    spacing.push_back(static_cast<double>(r[k].device_ns - r[k - 1].device_ns));
  }
  for (const ViveImuReading& x : r) gyro.push_back(Norm(x.gyro_radps));
  const double quiet = Median(gyro);
  for (const ViveImuReading& x : r) {
    if (Norm(x.gyro_radps) <= quiet) acc.push_back(Norm(x.accel_mps2));
  }
  ImuStreamStats s;
  const double spacing_ns = Median(spacing);
  s.sample_rate_hz = spacing_ns > 0 ? 1e9 / spacing_ns : 0;
  s.accel_rest_mps2_median = Median(acc);
  return s;
}

StatusOr<std::unique_ptr<ViveImuDevice>> ViveImuDevice::Open(HidBackend* backend,
                                                             const HidDeviceInfo& info,
                                                             const ViveImuDeviceOptions& o) {
  if (o.ring_slots < 2 || o.read_timeout_ms <= 0) {
    return Status::InvalidArgument("ViveImuDeviceOptions: ring_slots >= 2, read_timeout_ms > 0");
  }
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<HidDevice> device, backend->Open(info.path));
  std::unique_ptr<ViveImuDevice> d(new ViveImuDevice(std::move(device), o));
  VRG_RETURN_IF_ERROR(d->Init());
  // Feature reports are done: from here on only the reader thread touches the device.
  if (o.reader_thread) d->reader_ = std::thread([p = d.get()] { p->Run(); });
  return d;
}

StatusOr<std::string> ViveImuDevice::GetFeature(uint8_t id) {
  StatusOr<std::string> r = device_->GetFeature(id, 64);
  if (r.ok() && options_.raw_log) {
    // As in the reader: a failed append (disk full) must not stop the device, nor a later reopen;
    // the writer keeps the error and Close() reports it.
    (void)options_.raw_log->Append(
        {RawKind::kFeatureReply, options_.raw_stream, MonotonicNowNs(), *r});
  }
  return r;
}

Status ViveImuDevice::Init() {
  // Configuration: 0x10 resets the read pointer, then 0x11 chunks until the empty one.
  VRG_RETURN_IF_ERROR(GetFeature(0x10).status());
  ViveConfigReader reader;
  while (!reader.done()) {
    if (reader.chunks() >= kMaxConfigChunks) {
      return Status::DataLoss("config: no final chunk after " + std::to_string(kMaxConfigChunks));
    }
    VRG_ASSIGN_OR_RETURN(const std::string chunk, GetFeature(0x11));
    VRG_RETURN_IF_ERROR(reader.AddChunk(chunk));
  }
  config_compressed_ = reader.compressed();
  VRG_ASSIGN_OR_RETURN(config_json_, InflateViveConfig(config_compressed_));
  VRG_ASSIGN_OR_RETURN(config_, ParseViveConfig(config_json_));
  // IMU ranges: byte 1 gyro index, byte 2 accel index. Not every device answers.
  StatusOr<std::string> range = GetFeature(0x01);
  if (range.ok() && range->size() >= 3) {
    StatusOr<double> g = ViveGyroRangeDps(static_cast<uint8_t>((*range)[1]));
    StatusOr<double> a = ViveAccelRangeG(static_cast<uint8_t>((*range)[2]));
    if (g.ok() && a.ok()) {
      gyro_range_dps_ = *g;
      accel_range_g_ = *a;
      range_source_ = "feature_0x01";
    }
  }
  return Status::Ok();
}

ViveImuDevice::~ViveImuDevice() {
  stop_.store(true);
  if (reader_.joinable()) reader_.join();
}

bool ViveImuDevice::ReadOnce(int timeout_ms, RawReport* raw) {
  StatusOr<std::string> r = device_->Read(timeout_ms);
  if (!r.ok()) {
    lost_reason_ = r.status().message();
    if (options_.raw_log) {
      (void)options_.raw_log->Append(
          {RawKind::kDeviceLost, options_.raw_stream, MonotonicNowNs(), lost_reason_});
    }
    lost_.store(true);
    return false;
  }
  if (r->empty()) return false;
  raw->host_ns = MonotonicNowNs();
  if (options_.raw_log) {
    // A failed append (disk full) must not stop the device; the writer keeps the error.
    (void)options_.raw_log->Append({RawKind::kInputReport, options_.raw_stream, raw->host_ns, *r});
  }
  raw->length = static_cast<uint8_t>(std::min<size_t>(r->size(), raw->bytes.size()));
  std::memcpy(raw->bytes.data(), r->data(), raw->length);
  return true;
}

void ViveImuDevice::Run() {
  RawReport raw;
  while (!stop_.load(std::memory_order_relaxed) && !lost_.load()) {
    if (ReadOnce(options_.read_timeout_ms, &raw)) ring_.TryPush(raw);  // full: dropped, counted
  }
}

std::string ViveImuDevice::lost_reason() const { return lost_.load() ? lost_reason_ : ""; }

Status ViveImuDevice::Decode(const RawReport& raw, std::vector<ViveImuReading>* out) {
  if (raw.length != kViveImuReportSize || static_cast<uint8_t>(raw.bytes[0]) != 0x20) {
    ++other_reports_;
    return Status::Ok();
  }
  ++reports_;
  const double ka = accel_range_g_ * kGravity / 32768.0;
  const double kg = gyro_range_dps_ * M_PI / 180.0 / 32768.0;
  const ViveConfig& c = config_;
  scratch_.clear();
  VRG_RETURN_IF_ERROR(decoder_.Add(std::string_view(raw.bytes.data(), raw.length), &scratch_));
  for (const ViveImuSample& s : scratch_) {
    ViveImuReading r;
    r.device_ns = s.device_ns;
    r.host_ns = raw.host_ns;
    r.accel_mps2 = {s.raw.accel[0] * ka * c.acc_scale.x - c.acc_bias.x,
                    s.raw.accel[1] * ka * c.acc_scale.y - c.acc_bias.y,
                    s.raw.accel[2] * ka * c.acc_scale.z - c.acc_bias.z};
    r.gyro_radps = {s.raw.gyro[0] * kg * c.gyro_scale.x - c.gyro_bias.x,
                    s.raw.gyro[1] * kg * c.gyro_scale.y - c.gyro_bias.y,
                    s.raw.gyro[2] * kg * c.gyro_scale.z - c.gyro_bias.z};
    out->push_back(r);
  }
  return Status::Ok();
}

Status ViveImuDevice::Poll(std::vector<ViveImuReading>* out) {
  RawReport raw;
  if (!options_.reader_thread) {
    while (!lost_.load() && ReadOnce(0, &raw)) VRG_RETURN_IF_ERROR(Decode(raw, out));
    return Status::Ok();
  }
  while (ring_.TryPop(&raw)) VRG_RETURN_IF_ERROR(Decode(raw, out));
  return Status::Ok();
}

StatusOr<std::vector<HidDeviceInfo>> FindViveImuInterfaces(HidBackend* backend) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> all, backend->Enumerate(0x28de, 0));
  std::vector<HidDeviceInfo> out;
  for (const HidDeviceInfo& d : all) {
    if (d.interface_number == 0 &&
        (d.product_id == 0x2000 || d.product_id == 0x2300 || d.product_id == 0x2101)) {
      out.push_back(d);
    }
  }
  return out;
}

ImuAxisSigns ImuAxisSignsFor(uint16_t product_id, const ViveConfig& config) {
  std::string model = config.model_number;
  for (char& ch : model) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const bool tracker =
      model.find("tracker") != std::string::npos || model.find("controller") != std::string::npos;
  ImuAxisSigns s;
  if (tracker) return s;
  if (product_id == 0x2000 && model.find("vive") != std::string::npos &&
      model.find("pro") == std::string::npos) {
    s = {{1, -1, -1}, true, "Vive"};
  } else if (product_id == 0x2300 && model.find("vive pro") != std::string::npos) {
    s = {{-1, 1, -1}, true, "Vive Pro"};
  }
  return s;
}

}  // namespace vrg
