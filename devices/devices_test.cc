// The device parsers on real traffic: public usbmon captures of an original Vive HMD and a wired
// Vive Tracker (tests/data/usb-captures, MIT), checked against the facts in
// layout of the IMU report (id 0x20) that Monado's and OpenHMD's Vive drivers decode.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/random.h"
#include "core/time.h"
#include "devices/hid/usbmon_pcap.h"
#include "devices/vive/vive_capture.h"
#include "devices/vive/vive_config.h"
#include "devices/vive/vive_imu.h"

namespace vrg {
namespace {

struct ImuStats {
  int64_t reports = 0, samples = 0, lost = 0;
  int64_t distinct_slot_samples = 0;  // independent count: distinct timestamps over every slot
  int64_t median_spacing_ticks = 0;
  double median_accel_raw = 0;  // |acc| in raw units, at the median
  double seconds = 0;
};

ImuStats Decode(const std::string& file, uint16_t bus, uint8_t device) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(std::string(VRG_CAPTURES) + "/" + file);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  ImuStats s;
  if (!c.ok()) return s;
  EXPECT_EQ(c->link_type, 220u);
  const std::vector<const UsbPacket*> in = InterruptIn(*c, bus, device, 0x81);
  ViveImuDecoder dec;
  std::vector<ViveImuSample> samples;
  std::vector<uint32_t> slot_ticks;
  for (const UsbPacket* p : in) {
    if (p->data.empty() || static_cast<uint8_t>(p->data[0]) != 0x20) continue;
    EXPECT_EQ(p->data.size(), kViveImuReportSize);
    EXPECT_TRUE(dec.Add(p->data, &samples).ok());
    const StatusOr<std::array<ViveImuRawSample, 3>> parsed = ParseViveImuReport(p->data);
    if (parsed.ok()) {
      for (const ViveImuRawSample& x : *parsed) slot_ticks.push_back(x.ticks);
    }
    ++s.reports;
  }
  std::sort(slot_ticks.begin(), slot_ticks.end());
  s.distinct_slot_samples = std::unique(slot_ticks.begin(), slot_ticks.end()) - slot_ticks.begin();
  s.samples = static_cast<int64_t>(samples.size());
  s.lost = dec.lost_samples();
  std::vector<int64_t> dt;
  std::vector<double> acc;
  for (size_t i = 1; i < samples.size(); ++i) {
    EXPECT_GT(samples[i].device_ns, samples[i - 1].device_ns);  // unwrapped: strictly increasing
    dt.push_back(static_cast<int64_t>(
        static_cast<uint32_t>(samples[i].raw.ticks - samples[i - 1].raw.ticks)));
  }
  for (const ViveImuSample& x : samples) {
    acc.push_back(std::sqrt(double(x.raw.accel[0]) * x.raw.accel[0] +
                            double(x.raw.accel[1]) * x.raw.accel[1] +
                            double(x.raw.accel[2]) * x.raw.accel[2]));
  }
  if (!dt.empty()) {
    std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
    s.median_spacing_ticks = dt[dt.size() / 2];
    std::nth_element(acc.begin(), acc.begin() + acc.size() / 2, acc.end());
    s.median_accel_raw = acc[acc.size() / 2];
    s.seconds = NsToSeconds(samples.back().device_ns - samples.front().device_ns);
  }
  return s;
}

TEST(ViveImu, OriginalViveCapture) {
  // The HMD's lighthouse FPGA: bus 1, device 62 (vive_cal.pcap.gz.usbdevs), IMU on EP 0x81.
  const ImuStats s = Decode("vive_cal.pcap.gz", 1, 62);
  EXPECT_EQ(s.reports, 20569);                     // reference: 20 569 reports of 52 bytes
  EXPECT_NEAR(s.median_spacing_ticks, 47983, 50);  // 1 kHz samples at 48 MHz
  EXPECT_NEAR(s.seconds, 22.4, 0.6);               // ~22.4 s
  // Every distinct sample in any slot is decoded exactly once (the 32-bit ticks do not wrap within
  // 22 s); the redundancy recovers single missed reports, longer gaps (the reference lists gaps of
  // 11, 12 and 46 samples between reports) lose samples, and those are counted.
  EXPECT_EQ(s.samples, s.distinct_slot_samples);
  EXPECT_GT(s.samples, s.reports);
  EXPECT_GE(s.lost, 46 - 3);
  // Decoded + counted-lost samples vs the 48 MHz clock at 1 kHz: measured 22 246 vs 22 356
  // (0.5 % short; the 8-bit sequence number cannot see gaps of 256 samples or more).
  EXPECT_NEAR(static_cast<double>(s.samples + s.lost), s.seconds * 1000, 0.01 * s.seconds * 1000);
  // At rest |acc| ~ 1 g with the default +-4 g range: raw 32768 = 4 g.
  const double g = s.median_accel_raw * (*ViveAccelRangeG(1)) / 32768.0;
  EXPECT_NEAR(g, 0.996, 0.02);
}

TEST(ViveImu, WiredTrackerCapture) {
  const ImuStats s = Decode("tracker-gen2-wired-buttons.pcap.gz", 1, 12);  // 28de:2300 "T2"
  EXPECT_GT(s.reports, 100);
  EXPECT_NEAR(s.median_spacing_ticks, 191744, 200);  // 250 Hz
  // |acc| is 0.5 g under +-4 g: this device runs +-8 g (the range must be read per device).
  EXPECT_NEAR(s.median_accel_raw * (*ViveAccelRangeG(1)) / 32768.0, 0.5, 0.03);
  EXPECT_NEAR(s.median_accel_raw * (*ViveAccelRangeG(2)) / 32768.0, 1.0, 0.06);
}

TEST(ViveImu, ReportsAreValidatedAndRangesBounded) {
  std::string r(52, '\0');
  r[0] = 0x21;
  StatusOr<std::array<ViveImuRawSample, 3>> p = ParseViveImuReport(r);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("byte 0: report id 33"), std::string::npos)
      << p.status().message();
  EXPECT_FALSE(ParseViveImuReport(r.substr(0, 40)).ok());
  EXPECT_FALSE(ViveAccelRangeG(5).ok());
  EXPECT_EQ(*ViveGyroRangeDps(1), 500.0);
  // Tick wrap-around: 2^32 ticks later is still later.
  ViveImuDecoder dec;
  std::vector<ViveImuSample> out;
  r[0] = 0x20;
  auto put = [&](int slot, uint32_t ticks, uint8_t seq) {
    std::memcpy(&r[1 + 17 * slot + 12], &ticks, 4);
    r[1 + 17 * slot + 16] = static_cast<char>(seq);
  };
  put(0, 0xfffff000u, 254);
  put(1, 0xfffff000u - 48000, 253);
  put(2, 0xfffff000u - 96000, 252);
  ASSERT_TRUE(dec.Add(r, &out).ok());
  put(0, 0x00010000u, 1);  // wrapped, and seq 255, 0 lost
  ASSERT_TRUE(dec.Add(r, &out).ok());
  ASSERT_EQ(out.size(), 4u);
  EXPECT_GT(out[3].device_ns, out[2].device_ns);
  EXPECT_NEAR(static_cast<double>(out[3].device_ns - out[2].device_ns),
              (0x00010000u + 0x1000u) / 48e6 * 1e9, 1);
  EXPECT_EQ(dec.lost_samples(), 2);
  ASSERT_TRUE(dec.Add(r, &out).ok());  // the same report again
  EXPECT_EQ(dec.duplicate_reports(), 1);

  // 256 samples dropped (a full ring, a stalled bus): the sequence number is back where it was,
  // but the clock says newer. Samples at a steady 1 ms first, so the decoder knows the spacing.
  ViveImuDecoder steady;
  out.clear();
  uint32_t ticks = 1000;
  uint8_t seq = 10;
  for (int k = 0; k < 5; ++k) {
    for (int slot = 0; slot < 3; ++slot) put(slot, ticks - 48000 * (2 - slot), seq - (2 - slot));
    ASSERT_TRUE(steady.Add(r, &out).ok());
    ticks += 48000;
    ++seq;
  }
  const size_t before = out.size();
  EXPECT_EQ(steady.lost_samples(), 0);
  ticks += 256 * 48000;  // the newest slot: 257 samples on, its seq + 256: the same number
  for (int slot = 0; slot < 3; ++slot) put(slot, ticks - 48000 * (2 - slot), seq - (2 - slot));
  ASSERT_TRUE(steady.Add(r, &out).ok());
  ASSERT_EQ(out.size(), before + 3) << "newer by the clock, not duplicates";
  EXPECT_EQ(steady.duplicate_reports(), 0);
  EXPECT_EQ(steady.lost_samples(), 256 - 2);
  EXPECT_NEAR(static_cast<double>(out.back().device_ns - out[before - 1].device_ns), 257 * 1e6, 1)
      << "257 ms on, the 254 samples before the report's three missing";
}

TEST(UsbmonPcap, DamagedInputIsNamedNeverCrashes) {
  const std::string good = [] {
    StatusOr<UsbCapture> c =
        ReadUsbmonPcap(std::string(VRG_CAPTURES) + "/tracker-gen2-wired-buttons.pcap.gz");
    return c.ok() ? std::string("ok") : std::string();
  }();
  ASSERT_EQ(good, "ok");
  EXPECT_FALSE(ParseUsbmonPcap("short", "x.pcap").ok());
  std::string bytes(24, '\0');
  const uint32_t magic = 0xa1b2c3d4, link = 1;
  std::memcpy(&bytes[0], &magic, 4);
  std::memcpy(&bytes[20], &link, 4);
  StatusOr<UsbCapture> c = ParseUsbmonPcap(bytes, "eth.pcap");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("eth.pcap: byte 20: link type 1"), std::string::npos)
      << c.status().message();
  // A capture cut mid-record keeps the whole records before the cut and says where it ends.
  {
    std::string whole = bytes;
    const uint32_t usb = 220;
    std::memcpy(&whole[20], &usb, 4);
    std::string record(16 + 64, '\0');
    const uint32_t incl = 64;
    std::memcpy(&record[8], &incl, 4);
    whole += record + record;
    StatusOr<UsbCapture> both = ParseUsbmonPcap(whole, "two.pcap");
    ASSERT_TRUE(both.ok()) << both.status().ToString();
    EXPECT_EQ(both->packets.size(), 2u);
    EXPECT_EQ(both->truncated, "");
    StatusOr<UsbCapture> cut = ParseUsbmonPcap(whole.substr(0, whole.size() - 10), "cut.pcap");
    ASSERT_TRUE(cut.ok()) << cut.status().ToString();
    EXPECT_EQ(cut->packets.size(), 1u);
    EXPECT_EQ(cut->truncated, "byte 104: the capture ends inside a record of 64 bytes");
  }
  // Random garbage after a valid header: an error or a result, never a crash.
  Rng rng(5);
  for (int t = 0; t < 200; ++t) {
    std::string g = bytes;
    const uint32_t usb = 220;
    std::memcpy(&g[20], &usb, 4);
    for (int i = 0; i < 200; ++i) g.push_back(static_cast<char>(rng.UniformInt(256)));
    (void)ParseUsbmonPcap(g, "g.pcap");
    for (size_t i = 0; i + 52 <= g.size(); i += 52)
      (void)ParseViveImuReport(std::string_view(g).substr(i, 52));
  }
}

UsbCapture Load(const std::string& file) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(std::string(VRG_CAPTURES) + "/" + file);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *std::move(c) : UsbCapture();
}

const ViveDeviceSummary* FindDevice(const std::vector<ViveDeviceSummary>& all, int device) {
  for (const ViveDeviceSummary& d : all) {
    if (d.device == device) return &d;
  }
  return nullptr;
}

TEST(ViveCapture, ConfigurationsInflateAndParseAndGravityIsOneG) {
  // Original Vive HMD capture: the HMD (device 62) and a paired controller (61) read their
  // configuration; the HMD streams its IMU.
  const std::vector<ViveDeviceSummary> vive = SummarizeViveCapture(Load("vive_cal.pcap.gz"));
  const ViveDeviceSummary* hmd = FindDevice(vive, 62);
  ASSERT_NE(hmd, nullptr);
  ASSERT_TRUE(hmd->config.has_value()) << hmd->config_error;
  EXPECT_EQ(hmd->config_chunks, 58) << "57 data chunks and the empty final one";
  EXPECT_EQ(hmd->config_compressed_bytes, 3530u);
  EXPECT_EQ(hmd->config_json_bytes, 16650u);
  EXPECT_EQ(hmd->config->model_number, "Vive MV");
  EXPECT_EQ(hmd->config->device_class, "hmd");
  EXPECT_EQ(hmd->config->photodiodes, 32);
  EXPECT_NE(hmd->config->acc_scale.x, 1.0) << "calibration read from the JSON";
  EXPECT_EQ(hmd->imu_endpoint, 0x81);
  EXPECT_EQ(hmd->imu_reports, 20569);
  EXPECT_NEAR(hmd->sample_rate_hz, 1000, 2);
  EXPECT_NEAR(hmd->accel_rest_mps2_median, 9.81, 0.1);
  EXPECT_EQ(hmd->accel_range_g, 4);
  EXPECT_EQ(hmd->accel_range_source, "inferred_from_gravity") << "the capture lacks the 0x01 reply";
  // Every sample is accounted for: delivered, or inside a time gap (which also catches gaps the
  // 8-bit sequence number wraps over).
  const double span_s = (hmd->imu_samples - 1 + hmd->time_gap_samples) / hmd->sample_rate_hz;
  EXPECT_NEAR(hmd->mean_rate_hz * span_s, hmd->imu_samples - 1, 0.01 * hmd->imu_samples);
  EXPECT_GE(hmd->time_gap_samples, hmd->sequence_gaps);
  const ViveDeviceSummary* controller = FindDevice(vive, 61);
  ASSERT_NE(controller, nullptr);
  ASSERT_TRUE(controller->config.has_value()) << controller->config_error;
  EXPECT_EQ(controller->config_json_bytes, 8198u);
  EXPECT_EQ(controller->config->device_class, "controller");

  // The wired gen-2 tracker: configuration under "imu", 22 photodiodes, IMU at 250 Hz, +-8 g.
  const std::vector<ViveDeviceSummary> t =
      SummarizeViveCapture(Load("tracker-gen2-wired-buttons.pcap.gz"));
  const ViveDeviceSummary* tracker = FindDevice(t, 12);
  ASSERT_NE(tracker, nullptr);
  ASSERT_TRUE(tracker->config.has_value()) << tracker->config_error;
  EXPECT_EQ(tracker->config_json_bytes, 8735u);
  EXPECT_EQ(tracker->config->model_number, "VIVE Tracker Pro MV");
  EXPECT_EQ(tracker->config->device_class, "generic_tracker");
  EXPECT_EQ(tracker->config->photodiodes, 22);
  EXPECT_NEAR(tracker->sample_rate_hz, 250, 2);
  EXPECT_EQ(tracker->accel_range_g, 8);
  EXPECT_NEAR(tracker->accel_rest_mps2_median, 9.81, 0.3);
}

TEST(ViveConfig, BadChunksStreamsAndJsonAreNamed) {
  ViveConfigReader r;
  EXPECT_NE(r.AddChunk(std::string("\x12\x01x", 3)).message().find("chunk 0, byte 0: report id 18"),
            std::string::npos);
  EXPECT_NE(r.AddChunk(std::string("\x11\x46", 2)).message().find("byte 1: length 70 > 62"),
            std::string::npos);
  EXPECT_NE(r.AddChunk(std::string("\x11\x05"
                                   "ab",
                                   4))
                .message()
                .find("exceeds the report"),
            std::string::npos);
  // A real stream: compress a JSON document, split it into 0x11 chunks, read it back.
  const std::string json =
      R"({"model_number": "Test MV", "imu": {"acc_scale": [1.01, 0.99, 1.0], "acc_bias": [0.1, 0, 0]},
          "lighthouse_config": {"modelPoints": [[0,0,0],[1,0,0]]}})";
  std::string z(compressBound(json.size()), '\0');
  uLongf zn = z.size();
  ASSERT_EQ(compress(reinterpret_cast<Bytef*>(z.data()), &zn,
                     reinterpret_cast<const Bytef*>(json.data()), json.size()),
            Z_OK);
  z.resize(zn);
  ViveConfigReader good;
  for (size_t at = 0; at < z.size(); at += 62) {
    const std::string part = z.substr(at, 62);
    ASSERT_TRUE(good.AddChunk(std::string("\x11") + char(part.size()) + part).ok());
  }
  ASSERT_TRUE(good.AddChunk(std::string("\x11\x00", 2)).ok());
  EXPECT_TRUE(good.done());
  EXPECT_FALSE(good.AddChunk(std::string("\x11\x00", 2)).ok()) << "nothing after the end";
  StatusOr<std::string> inflated = InflateViveConfig(good.compressed());
  ASSERT_TRUE(inflated.ok()) << inflated.status().ToString();
  EXPECT_EQ(*inflated, json);
  StatusOr<ViveConfig> c = ParseViveConfig(*inflated);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->model_number, "Test MV");
  EXPECT_EQ(c->acc_scale.x, 1.01);
  EXPECT_EQ(c->photodiodes, 2);
  EXPECT_NE(InflateViveConfig(good.compressed().substr(0, 10))
                .status()
                .message()
                .find("not a complete zlib stream"),
            std::string::npos);
  EXPECT_NE(ParseViveConfig("{\"acc_scale\": [1, 2]}").status().message().find("'acc_scale'"),
            std::string::npos);
  EXPECT_FALSE(ParseViveConfig("not json").ok());
}

}  // namespace
}  // namespace vrg
