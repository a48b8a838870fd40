#include "devices/vive/vive_capture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

#include "devices/vive/vive_imu.h"

namespace vrg {
namespace {

constexpr double kGravity = 9.80665;

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

using DeviceKey = std::pair<int, int>;  // bus, device

// What a capture's packets say per device, before decoding.
struct CaptureScan {
  std::map<DeviceKey, ViveDeviceSummary> devices;
  std::map<DeviceKey, ViveConfigReader> configs;
  std::map<DeviceKey, int> accel_range_index;
  std::map<DeviceKey, int> imu_endpoint;
};

// One pass over the completed transfers: feature report 0x11 chunks (the config), 0x01 replies
// (the accelerometer range) and the first interrupt-IN endpoint that carries IMU reports.
CaptureScan ScanPackets(const UsbCapture& c) {
  CaptureScan scan;
  for (const UsbPacket& p : c.packets) {
    if (p.event != 'C' || p.status != 0 || p.data.empty()) continue;
    const DeviceKey key{p.bus, p.device};
    const uint8_t id = static_cast<uint8_t>(p.data[0]);
    if (p.transfer == 2) {  // control: feature report replies carry the report id first
      if (id == 0x11) {
        ViveConfigReader& r = scan.configs[key];
        ViveDeviceSummary& d = scan.devices[key];
        if (r.done() || !d.config_error.empty()) continue;  // a second read: keep the first
        const Status st = r.AddChunk(p.data);
        if (!st.ok()) d.config_error = st.message();
      } else if (id == 0x01 && p.data.size() >= 3) {
        scan.accel_range_index[key] = static_cast<uint8_t>(p.data[2]);
      }
    } else if (p.transfer == 1 && (p.endpoint & 0x80) && id == 0x20 &&
               p.data.size() == kViveImuReportSize && !scan.imu_endpoint.count(key)) {
      scan.imu_endpoint[key] = p.endpoint;
    }
  }
  for (auto& [key, d] : scan.devices) {
    d.bus = key.first;
    d.device = key.second;
  }
  return scan;
}

// The config's chunks inflated and parsed into `d` (or why not).
void DecodeConfig(const ViveConfigReader& r, ViveDeviceSummary* d) {
  d->config_chunks = r.chunks();
  d->config_compressed_bytes = r.compressed().size();
  if (!d->config_error.empty()) return;
  if (!r.done()) {
    d->config_error = "config: the capture ends before the final (empty) chunk";
    return;
  }
  StatusOr<std::string> json = InflateViveConfig(r.compressed());
  if (!json.ok()) {
    d->config_error = json.status().message();
    return;
  }
  d->config_json_bytes = json->size();
  StatusOr<ViveConfig> config = ParseViveConfig(*json);
  if (config.ok()) {
    d->config = *config;
  } else {
    d->config_error = config.status().message();
  }
}

// The nominal rate from the median spacing; pauses in the capture show up as time gaps.
void MeasureRates(const std::vector<ViveImuSample>& samples, ViveDeviceSummary* d) {
  if (samples.size() < 2) return;
  std::vector<double> spacing;
  for (size_t i = 1; i < samples.size(); ++i) {
    spacing.push_back(static_cast<double>(samples[i].device_ns - samples[i - 1].device_ns));
  }
  const double median_ns = Median(spacing);
  d->sample_rate_hz = median_ns > 0 ? 1e9 / median_ns : 0;
  const double span = (samples.back().device_ns - samples.front().device_ns) * 1e-9;
  d->mean_rate_hz = span > 0 ? (samples.size() - 1) / span : 0;
  for (double s : spacing) {
    if (median_ns > 0 && s > 1.5 * median_ns) {
      ++d->time_gaps;
      d->time_gap_samples += std::llround(s / median_ns) - 1;
    }
  }
}

// |acc| (calibrated, m/s^2) over the quieter half of the samples (by |gyro|): the device at rest,
// with the accelerometer's full scale from the capture's 0x01 reply (`range_index`), or else the
// one that makes gravity closest to 1 g.
void MeasureGravity(const std::vector<ViveImuSample>& samples, std::optional<int> range_index,
                    ViveDeviceSummary* d) {
  std::vector<double> gyro;
  for (const ViveImuSample& s : samples) {
    gyro.push_back(std::hypot(s.raw.gyro[0], s.raw.gyro[1], s.raw.gyro[2]));
  }
  const double quiet = Median(gyro);
  const ViveConfig config = d->config.value_or(ViveConfig());
  auto calibrated = [&](const ViveImuSample& s, double range_g) {
    const double k = range_g * kGravity / 32768.0;
    Vec3d a(s.raw.accel[0] * k * config.acc_scale.x - config.acc_bias.x,
            s.raw.accel[1] * k * config.acc_scale.y - config.acc_bias.y,
            s.raw.accel[2] * k * config.acc_scale.z - config.acc_bias.z);
    return Norm(a);
  };
  auto rest_median = [&](double range_g) {
    std::vector<double> v;
    for (const ViveImuSample& s : samples) {
      if (std::hypot(s.raw.gyro[0], s.raw.gyro[1], s.raw.gyro[2]) <= quiet) {
        v.push_back(calibrated(s, range_g));
      }
    }
    return Median(v);
  };
  if (range_index && ViveAccelRangeG(*range_index).ok()) {
    d->accel_range_g = *ViveAccelRangeG(*range_index);
    d->accel_range_source = "feature_0x01";
  } else {
    // The reply is not in the capture: the full scale that makes gravity closest to 1 g.
    double best = INFINITY;
    for (int a = 0; a <= 4; ++a) {
      const double range = *ViveAccelRangeG(a);
      const double err = std::abs(rest_median(range) - kGravity);
      if (err < best) {
        best = err;
        d->accel_range_g = range;
      }
    }
    d->accel_range_source = "inferred_from_gravity";
  }
  d->accel_rest_mps2_median = rest_median(d->accel_range_g);
}

// The IMU reports on `endpoint` decoded into `d`: counts, rates, gaps and gravity.
void DecodeImu(const UsbCapture& c, const DeviceKey& key, int endpoint,
               std::optional<int> range_index, ViveDeviceSummary* d) {
  d->bus = key.first;
  d->device = key.second;
  d->imu_endpoint = endpoint;
  ViveImuDecoder decoder;
  std::vector<ViveImuSample> samples;
  for (const UsbPacket* p : InterruptIn(c, key.first, key.second, endpoint)) {
    if (static_cast<uint8_t>(p->data[0]) != 0x20 || p->data.size() != kViveImuReportSize) continue;
    ++d->imu_reports;
    (void)decoder.Add(p->data, &samples);
  }
  d->imu_samples = static_cast<int64_t>(samples.size());
  d->sequence_gaps = decoder.lost_samples();
  d->duplicate_reports = decoder.duplicate_reports();
  MeasureRates(samples, d);
  MeasureGravity(samples, range_index, d);
}

}  // namespace

std::vector<ViveDeviceSummary> SummarizeViveCapture(const UsbCapture& c) {
  CaptureScan scan = ScanPackets(c);
  for (auto& [key, r] : scan.configs) DecodeConfig(r, &scan.devices[key]);
  for (const auto& [key, endpoint] : scan.imu_endpoint) {
    std::optional<int> range_index;
    if (scan.accel_range_index.count(key)) range_index = scan.accel_range_index[key];
    DecodeImu(c, key, endpoint, range_index, &scan.devices[key]);
  }
  std::vector<ViveDeviceSummary> out;
  for (auto& [key, d] : scan.devices) out.push_back(std::move(d));
  return out;
}

nlohmann::json ViveDeviceSummary::ToJson() const {
  nlohmann::json j = {{"bus", bus},
                      {"device", device},
                      {"imu_endpoint", imu_endpoint},
                      {"imu_reports", imu_reports},
                      {"imu_samples", imu_samples},
                      {"sample_rate_hz", sample_rate_hz},
                      {"mean_rate_hz", mean_rate_hz},
                      {"time_gaps", time_gaps},
                      {"time_gap_samples", time_gap_samples},
                      {"sequence_gaps", sequence_gaps},
                      {"duplicate_reports", duplicate_reports},
                      {"accel_range_g", accel_range_g},
                      {"accel_range_source", accel_range_source},
                      {"accel_rest_mps2_median", accel_rest_mps2_median},
                      {"config_chunks", config_chunks},
                      {"config_compressed_bytes", config_compressed_bytes},
                      {"config_json_bytes", config_json_bytes},
                      {"model_number", config ? config->model_number : ""},
                      {"serial", config ? config->serial : ""},
                      {"device_class", config ? config->device_class : ""},
                      {"photodiodes", config ? config->photodiodes : 0}};
  if (!config_error.empty()) j["config_error"] = config_error;
  return j;
}

std::vector<UsbStreamSummary> SummarizeUsbStreams(const UsbCapture& c) {
  std::map<std::tuple<int, int, int>, std::map<int, int64_t>> streams;
  for (const UsbPacket& p : c.packets) {
    if (p.event == 'C' && p.transfer == 1 && (p.endpoint & 0x80) && p.status == 0 &&
        !p.data.empty())
      ++streams[{p.bus, p.device, p.endpoint}][static_cast<uint8_t>(p.data[0])];
  }
  std::vector<UsbStreamSummary> out;
  for (const auto& [key, ids] : streams) {
    UsbStreamSummary s;
    std::tie(s.bus, s.device, s.endpoint) = key;
    s.report_ids = ids;
    if (ids.count(0x20)) {
      ViveImuDecoder dec;
      std::vector<ViveImuSample> samples;
      for (const UsbPacket* p : InterruptIn(c, s.bus, s.device, s.endpoint)) {
        if (static_cast<uint8_t>(p->data[0]) == 0x20 && p->data.size() == kViveImuReportSize)
          (void)dec.Add(p->data, &samples);
      }
      UsbStreamSummary::ViveImu imu;
      imu.samples = static_cast<int64_t>(samples.size());
      imu.lost_samples = dec.lost_samples();
      imu.duplicate_reports = dec.duplicate_reports();
      imu.seconds =
          samples.size() > 1 ? (samples.back().device_ns - samples.front().device_ns) * 1e-9 : 0;
      imu.rate_hz = imu.seconds > 0 ? (samples.size() - 1) / imu.seconds : 0;
      s.vive_imu = imu;
    }
    out.push_back(std::move(s));
  }
  return out;
}

nlohmann::json UsbStreamSummary::ToJson() const {
  nlohmann::json j = {{"bus", bus},
                      {"device", device},
                      {"endpoint", endpoint},
                      {"report_ids", nlohmann::json::object()}};
  for (const auto& [id, n] : report_ids) j["report_ids"][std::to_string(id)] = n;
  if (vive_imu) {
    j["vive_imu"] = {{"samples", vive_imu->samples},
                     {"lost_samples", vive_imu->lost_samples},
                     {"duplicate_reports", vive_imu->duplicate_reports},
                     {"seconds", vive_imu->seconds},
                     {"rate_hz", vive_imu->rate_hz}};
  }
  return j;
}

}  // namespace vrg
