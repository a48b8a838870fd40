// The Vive IMU driver run on real device traffic: the public captures served by CaptureHidBackend
// (feature-report replies and input reports as the device sent them), with faults injected.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include "core/file_util.h"
#include "core/test_util.h"  // ScratchDir (header-only)
#include "devices/hid/fake_hid.h"
#include "devices/hid/raw_hid_logger.h"
#include "devices/replay/raw_log.h"
#include "devices/vive/orientation_filter.h"
#include "devices/vive/vive_device.h"

namespace vrg {
namespace {

std::unique_ptr<CaptureHidBackend> Backend(const std::string& file) {
  const std::string path = std::string(VRG_CAPTURES) + "/" + file;
  StatusOr<UsbCapture> c = ReadUsbmonPcap(path);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  StatusOr<std::vector<CaptureDeviceId>> ids = ReadUsbdevs(path + ".usbdevs");
  EXPECT_TRUE(ids.ok()) << ids.status().ToString();
  return std::make_unique<CaptureHidBackend>(c.ok() ? *std::move(c) : UsbCapture(),
                                             ids.ok() ? *ids : std::vector<CaptureDeviceId>());
}

HidDeviceInfo Find(CaptureHidBackend* b, uint16_t vid, uint16_t pid, int interface_number) {
  StatusOr<std::vector<HidDeviceInfo>> all = b->Enumerate(vid, pid);
  EXPECT_TRUE(all.ok());
  for (const HidDeviceInfo& d : *all) {
    if (d.interface_number == interface_number) return d;
  }
  ADD_FAILURE() << "no " << vid << ":" << pid << " interface " << interface_number;
  return {};
}

// The HMD capture's IMU endpoint: 20,569 IMU reports and one other (id 0x00).
constexpr int64_t kHmdEndpointReports = 20570;

// Polls until `reports` reports were taken or dropped (at most 10 s).
std::vector<ViveImuReading> Drain(ViveImuDevice* d, int64_t reports) {
  std::vector<ViveImuReading> out;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (d->reports() + d->other_reports() + d->ring_overflow() < reports && !d->lost() &&
         std::chrono::steady_clock::now() < until) {
    EXPECT_TRUE(d->Poll(&out).ok());
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(d->Poll(&out).ok());
  return out;
}

// Waits (at most 5 s) for the reader to hit the device's unplug.
void WaitUntilLost(const ViveImuDevice* d) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!d->lost() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TEST(ViveImuDriver, OriginalViveHmdFromItsCapture) {
  auto backend = Backend("vive_cal.pcap.gz");
  const HidDeviceInfo imu = Find(backend.get(), 0x28de, 0x2000, 0);  // IMU: interface 0
  ViveImuDeviceOptions o;
  o.ring_slots = 32768;  // the whole capture fits: nothing is dropped
  StatusOr<std::unique_ptr<ViveImuDevice>> d = ViveImuDevice::Open(backend.get(), imu, o);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  // The init sequence, as data: 0x10, the config chunks until the empty one, then 0x01.
  const std::vector<std::string> req = backend->feature_requests();
  ASSERT_EQ(req.size(), 1u + 58u + 1u);
  EXPECT_EQ(req.front(), imu.path + ":0x10");
  EXPECT_EQ(req[1], imu.path + ":0x11");
  EXPECT_EQ(req.back(), imu.path + ":0x01");
  EXPECT_EQ((*d)->config().model_number, "Vive MV");
  EXPECT_EQ((*d)->config_json().size(), 16650u);
  EXPECT_EQ((*d)->range_source(), "default") << "the HMD's 0x01 reply is not in the capture";

  const std::vector<ViveImuReading> r = Drain(d->get(), kHmdEndpointReports);
  EXPECT_EQ((*d)->reports(), 20569);
  EXPECT_EQ((*d)->other_reports(), 1);
  EXPECT_EQ((*d)->ring_overflow(), 0);
  EXPECT_EQ(r.size(), 22075u) << "the same samples as the decoder alone";
  for (size_t i = 1; i < r.size(); ++i) ASSERT_GT(r[i].device_ns, r[i - 1].device_ns);
  std::vector<double> acc;
  for (const ViveImuReading& s : r) acc.push_back(Norm(s.accel_mps2));
  std::nth_element(acc.begin(), acc.begin() + acc.size() / 2, acc.end());
  EXPECT_NEAR(acc[acc.size() / 2], 9.81, 0.15) << "calibrated gravity at rest";
  EXPECT_FALSE((*d)->lost());
}

TEST(ViveImuDriver, ASlowConsumerLosesTheNewestReportsAndCountsThem) {
  auto backend = Backend("vive_cal.pcap.gz");
  ViveImuDeviceOptions o;
  o.ring_slots = 64;
  auto d = ViveImuDevice::Open(backend.get(), Find(backend.get(), 0x28de, 0x2000, 0), o);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the reader runs ahead
  std::vector<ViveImuReading> r;
  ASSERT_TRUE((*d)->Poll(&r).ok());
  EXPECT_EQ((*d)->reports() + (*d)->other_reports(), 64);
  EXPECT_EQ((*d)->ring_overflow(), kHmdEndpointReports - 64);
}

TEST(ViveImuDriver, UnplugIsReportedNotACrash) {
  auto backend = Backend("vive_cal.pcap.gz");
  const HidDeviceInfo imu = Find(backend.get(), 0x28de, 0x2000, 0);
  backend->UnplugAfter(imu.path, 1000);
  ViveImuDeviceOptions o;
  o.ring_slots = 2048;
  auto d = ViveImuDevice::Open(backend.get(), imu, o);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  const std::vector<ViveImuReading> r = Drain(d->get(), 1000);
  WaitUntilLost(d->get());
  ASSERT_TRUE((*d)->lost());
  EXPECT_NE((*d)->lost_reason().find("unplugged"), std::string::npos) << (*d)->lost_reason();
  std::vector<ViveImuReading> rest;
  ASSERT_TRUE((*d)->Poll(&rest).ok());
  EXPECT_EQ((*d)->reports() + (*d)->other_reports(), 1000)
      << "everything read before the unplug is delivered";
}

TEST(ViveImuDriver, WiredTrackerAndMissingDevices) {
  auto backend = Backend("tracker-gen2-wired-buttons.pcap.gz");
  auto d = ViveImuDevice::Open(backend.get(), Find(backend.get(), 0x28de, 0x2300, 0));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ((*d)->config().model_number, "VIVE Tracker Pro MV");
  EXPECT_EQ((*d)->config().photodiodes, 22);
  EXPECT_FALSE(backend->Open("capture:9:9:129").ok());
  EXPECT_FALSE(backend->Open("/dev/hidraw0").ok());
  // Interface 1 (lightcap, EP 0x82) exists too; the driver opens the IMU interface only.
  auto vive = Backend("vive_cal.pcap.gz");
  EXPECT_FALSE(Find(vive.get(), 0x28de, 0x2000, 1).path.empty());
}

double AngleBetween(const Quatd& a, const Quatd& b) {
  const double d = std::abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return 2 * std::acos(std::min(1.0, d));
}

TEST(OrientationFilter, HoldsTiltAgainstAGyroBiasAndLearnsIt) {
  // A device at rest, tilted 30 degrees and turned 40 degrees, with a biased gyro, at 1 kHz.
  const Quatd truth = Quatd::FromAxisAngle({0, 1, 0}, 0.7) * Quatd::FromAxisAngle({1, 0, 0}, 0.52);
  const Vec3d up_imu = truth.Conjugate().Rotate({0, 9.80665, 0});
  const Vec3d bias(0.01, -0.02, 0.005);
  OrientationFilter f;
  // 200 s: the bias estimate converges with the slow pole ki / kp = 0.025 /s (40 s).
  for (int k = 0; k <= 200000; ++k) f.Update(int64_t{k} * 1'000'000, bias, up_imu);
  ASSERT_TRUE(f.initialized());
  const Vec3d up_est = f.world_from_imu().Conjugate().Rotate({0, 1, 0});
  EXPECT_LT(std::acos(std::min(1.0, Dot(up_est, up_imu / Norm(up_imu)))), 0.5 * M_PI / 180);
  // Still: the whole bias is learnt (the zero-velocity update). Without it only the part across
  // gravity is observable.
  EXPECT_LT(Norm(f.gyro_bias() - bias), 1e-3);
  OrientationFilterOptions no_zupt;
  no_zupt.still_rate_radps = 0;
  OrientationFilter g_only(no_zupt);
  for (int k = 0; k <= 200000; ++k) g_only.Update(int64_t{k} * 1'000'000, bias, up_imu);
  const Vec3d err = g_only.gyro_bias() - bias;
  const Vec3d g = up_imu / Norm(up_imu);
  EXPECT_LT(Norm(err - g * Dot(err, g)), 1e-3);
  EXPECT_GT(std::abs(Dot(err, g)), 0.5 * std::abs(Dot(bias, g))) << "yaw bias unobservable";
}

TEST(OrientationFilter, TracksARotatingDevice) {
  // Tilted 20 degrees and spinning about the world's up at 1 rad/s for 6 s (ideal sensors).
  const Quatd tilt = Quatd::FromAxisAngle({0, 0, 1}, 0.35);
  OrientationFilter f;
  const double rate = 1.0;
  Quatd truth;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * 1e-3;
    truth = Quatd::FromAxisAngle({0, 1, 0}, rate * t) * tilt;
    const Vec3d gyro = truth.Conjugate().Rotate({0, rate, 0});  // body rates
    const Vec3d accel = truth.Conjugate().Rotate({0, 9.80665, 0});
    f.Update(int64_t{k} * 1'000'000, gyro, accel);
  }
  // Started at yaw 0 like the truth, so the whole orientation must match, not only the tilt.
  EXPECT_LT(AngleBetween(f.world_from_imu(), truth), 0.5 * M_PI / 180);
}

TEST(OrientationFilter, TheViveHmdCaptureSettlesLevelWithASmallBias) {
  auto backend = Backend("vive_cal.pcap.gz");
  ViveImuDeviceOptions o;
  o.ring_slots = 32768;
  auto d = ViveImuDevice::Open(backend.get(), Find(backend.get(), 0x28de, 0x2000, 0), o);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  const std::vector<ViveImuReading> r = Drain(d->get(), kHmdEndpointReports);
  ASSERT_GT(r.size(), 20000u);
  OrientationFilter f;
  Quatd at_half;
  for (size_t i = 0; i < r.size(); ++i) {
    f.Update(r[i].device_ns, r[i].gyro_radps, r[i].accel_mps2);
    if (i == r.size() / 2) at_half = f.world_from_imu();
  }
  EXPECT_LT(f.tilt_error_rad(), 1.0 * M_PI / 180);
  EXPECT_LT(Norm(f.gyro_bias()), 0.05) << "rad/s";
  // The headset lay still: over the second half (~11 s) its up direction stayed within 0.5
  // degrees, and so did its yaw once the zero-velocity update had learnt the bias (measured
  // 2026-12-13: 0.02 degrees; without that update yaw drifted 4.2 degrees, 0.38 degrees/s).
  const Vec3d up_half = at_half.Conjugate().Rotate({0, 1, 0});
  const Vec3d up_end = f.world_from_imu().Conjugate().Rotate({0, 1, 0});
  EXPECT_LT(std::acos(std::min(1.0, Dot(up_half, up_end))), 0.5 * M_PI / 180);
  EXPECT_LT(AngleBetween(at_half, f.world_from_imu()), 1.0 * M_PI / 180);
}

bool SameReadings(const std::vector<ViveImuReading>& a, const std::vector<ViveImuReading>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].device_ns != b[i].device_ns || !(a[i].accel_mps2 == b[i].accel_mps2) ||
        !(a[i].gyro_radps == b[i].gyro_radps)) {
      return false;
    }
  }
  return true;
}

TEST(RawLog, CapturedTrafficReplaysBitExactlyThroughTheDriver) {
  const std::string dir = testing::ScratchDir("raw_log_replay");
  const std::string path = dir + "/hmd.vrgraw";
  auto backend = Backend("vive_cal.pcap.gz");
  const HidDeviceInfo imu = Find(backend.get(), 0x28de, 0x2000, 0);
  backend->UnplugAfter(imu.path, 5000);  // the log ends with the unplug, which replays too
  std::vector<ViveImuReading> live;
  {
    auto log = RawLogWriter::Create(path, RawLogHeaderJson({imu}));
    ASSERT_TRUE(log.ok()) << log.status().ToString();
    ViveImuDeviceOptions o;
    o.ring_slots = 8192;
    o.raw_log = log->get();
    auto d = ViveImuDevice::Open(backend.get(), imu, o);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    live = Drain(d->get(), 5000);
    WaitUntilLost(d->get());
    ASSERT_TRUE((*d)->lost());
    d->reset();
    ASSERT_TRUE((*log)->Close().ok());
  }
  StatusOr<RawLog> raw = ReadRawLog(path);
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_TRUE(raw->truncated.empty()) << raw->truncated;
  // 0x10 and 58 x 0x11 replies (the HMD did not answer 0x01), the reports, the unplug.
  EXPECT_EQ(raw->records.size(), 59u + 5000u + 1u);

  auto replay = RawLogHidBackend::Load(path);
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  StatusOr<std::vector<HidDeviceInfo>> listed = (*replay)->Enumerate(0x28de, 0x2000);
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 1u);
  ViveImuDeviceOptions o;
  o.ring_slots = 8192;
  auto d = ViveImuDevice::Open(replay->get(), (*listed)[0], o);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ((*d)->config_json().size(), 16650u);
  const std::vector<ViveImuReading> again = Drain(d->get(), 5000);
  EXPECT_TRUE(SameReadings(live, again)) << live.size() << " vs " << again.size();
  WaitUntilLost(d->get());
  EXPECT_TRUE((*d)->lost()) << "the recorded unplug replays";
  // A feature report the log holds no reply to names the file, the stream and its records.
  auto raw_device = (*replay)->Open((*listed)[0].path);
  ASSERT_TRUE(raw_device.ok());
  const StatusOr<std::string> missing = (*raw_device)->GetFeature(0x17, 64);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find(path + ": stream 0 (records from byte "),
            std::string::npos)
      << missing.status().message();
  EXPECT_NE(missing.status().message().find("feature report 23 requested, but the log holds no"),
            std::string::npos)
      << missing.status().message();

  // Paced by a gate on the log's clock, without a reader thread: a Poll takes exactly the reports
  // read by the gate's time, then the unplug once its time has come.
  std::vector<int64_t> report_ns;
  for (const RawRecord& r : raw->records) {
    if (r.kind == RawKind::kInputReport) report_ns.push_back(r.host_ns);
  }
  ASSERT_EQ(report_ns.size(), 5000u);
  int64_t gate = report_ns.front() - 1;
  auto paced = RawLogHidBackend::Load(path);
  ASSERT_TRUE(paced.ok());
  (*paced)->SetGate([&gate] { return gate; });
  o.reader_thread = false;
  auto sync = ViveImuDevice::Open(paced->get(), (*listed)[0], o);
  ASSERT_TRUE(sync.ok()) << sync.status().ToString();
  std::vector<ViveImuReading> got;
  ASSERT_TRUE((*sync)->Poll(&got).ok());
  EXPECT_TRUE(got.empty()) << "nothing read before the first report's time";
  gate = report_ns[2499];
  ASSERT_TRUE((*sync)->Poll(&got).ok());
  EXPECT_EQ((*sync)->reports() + (*sync)->other_reports(), 2500);
  ASSERT_LT(got.size(), live.size());
  EXPECT_TRUE(
      SameReadings(std::vector<ViveImuReading>(live.begin(), live.begin() + got.size()), got));
  EXPECT_FALSE((*sync)->lost());
  gate = std::numeric_limits<int64_t>::max();
  ASSERT_TRUE((*sync)->Poll(&got).ok());
  EXPECT_TRUE(SameReadings(live, got)) << live.size() << " vs " << got.size();
  EXPECT_TRUE((*sync)->lost()) << "then the unplug";
}

TEST(RawLog, ATruncatedOrDamagedLogKeepsEveryWholeRecord) {
  const std::string dir = testing::ScratchDir("raw_log_damage");
  const std::string path = dir + "/a.vrgraw";
  {
    auto log = RawLogWriter::Create(path, "{\"devices\": []}");
    ASSERT_TRUE(log.ok());
    for (int i = 0; i < 100; ++i) {
      ASSERT_TRUE((*log)->Append({RawKind::kInputReport, 0, i, std::string(52, char(i))}).ok());
    }
    ASSERT_TRUE((*log)->Close().ok());
  }
  EXPECT_FALSE(RawLogWriter::Create(path, "{}").ok()) << "never overwrites";
  std::string bytes = ReadFileToString(path).value();
  const size_t record = 4 + 1 + 2 + 8 + 52 + 4;
  // Cut in the middle of record 60 (a killed writer): 60 whole records remain.
  std::string cut = bytes.substr(0, bytes.size() - 40 * record + 10);
  std::ofstream(dir + "/cut.vrgraw", std::ios::binary) << cut;
  StatusOr<RawLog> r = ReadRawLog(dir + "/cut.vrgraw");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->records.size(), 60u);
  EXPECT_NE(r->truncated.find("incomplete record"), std::string::npos) << r->truncated;
  // A flipped byte in record 30: the reader skips that record, resynchronises on the next and
  // reads the rest, naming the damaged bytes.
  const size_t first = bytes.size() - 100 * record;
  bytes[first + 30 * record + 20] ^= 0x40;
  std::ofstream(dir + "/flip.vrgraw", std::ios::binary) << bytes;
  r = ReadRawLog(dir + "/flip.vrgraw");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->records.size(), 99u);
  EXPECT_EQ(r->records[30].host_ns, 31);
  EXPECT_EQ(r->records[30].offset, first + 31 * record);
  ASSERT_EQ(r->damaged.size(), 1u);
  EXPECT_EQ(r->damaged[0].first, first + 30 * record);
  EXPECT_EQ(r->damaged[0].second, first + 31 * record);
  EXPECT_EQ(r->truncated, "");
  EXPECT_EQ(r->DamageSummary(), "bytes " + std::to_string(first + 30 * record) + "-" +
                                    std::to_string(first + 31 * record) + " damaged");
  // Ten damaged records in a row and a cut end: both reported, every whole record kept.
  for (int k = 50; k < 60; ++k) bytes[first + k * record + 5] ^= 0x11;
  bytes.resize(bytes.size() - 7);
  r = ParseRawLog(bytes, "many.vrgraw");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->records.size(), 100u - 1 - 10 - 1);
  ASSERT_EQ(r->damaged.size(), 2u);
  EXPECT_EQ(r->damaged[1].first, first + 50 * record);
  EXPECT_EQ(r->damaged[1].second, first + 60 * record);
  EXPECT_NE(r->truncated.find("byte " + std::to_string(first + 99 * record)), std::string::npos)
      << r->truncated;
  std::ofstream(dir + "/junk.vrgraw") << "junk";
  EXPECT_NE(ReadRawLog(dir + "/junk.vrgraw").status().message().find("byte 0"), std::string::npos);
}

TEST(ViveImuDriver, AxisFixUpsPerModel) {
  ViveConfig c;
  c.model_number = "Vive MV";
  ImuAxisSigns s = ImuAxisSignsFor(0x2000, c);
  EXPECT_TRUE(s.known);
  EXPECT_EQ(s.sign, Vec3d(1, -1, -1));
  c.model_number = "Vive Pro MV";
  s = ImuAxisSignsFor(0x2300, c);
  EXPECT_TRUE(s.known);
  EXPECT_EQ(s.sign, Vec3d(-1, 1, -1));
  // Trackers and controllers (and unknown models) stay in the IMU's own axes.
  for (const auto& [pid, model] : std::vector<std::pair<uint16_t, std::string>>{
           {0x2300, "VIVE Tracker Pro MV"}, {0x2101, "Vive Controller MV"}, {0x2000, ""}}) {
    c.model_number = model;
    s = ImuAxisSignsFor(pid, c);
    EXPECT_FALSE(s.known) << model;
    EXPECT_EQ(s.sign, Vec3d(1, 1, 1)) << model;
  }
  // The models the public captures report.
  auto backend = Backend("vive_cal.pcap.gz");
  auto d = ViveImuDevice::Open(backend.get(), Find(backend.get(), 0x28de, 0x2000, 0));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(ImuAxisSignsFor(0x2000, (*d)->config()).model, "Vive");
}

TEST(RawHidLogger, LogsTheLightcapInterfaceRawAndTheUnplug) {
  auto backend = Backend("vive_cal.pcap.gz");
  const HidDeviceInfo lightcap = Find(backend.get(), 0x28de, 0x2000, 1);
  backend->UnplugAfter(lightcap.path, 500);
  const std::string path = testing::ScratchDir("raw_hid_logger") + "/lightcap.vrgraw";
  std::remove(path.c_str());
  auto log = RawLogWriter::Create(path, "{}");
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  {
    auto logger = RawHidLogger::Open(backend.get(), lightcap, log->get(), 2);
    ASSERT_TRUE(logger.ok()) << logger.status().ToString();
    for (int k = 0; k < 2000 && !(*logger)->lost(); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE((*logger)->lost());
    EXPECT_EQ((*logger)->reports(), 500);
  }
  ASSERT_TRUE((*log)->Close().ok());
  auto back = ReadRawLog(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->records.size(), 501u);
  for (size_t i = 0; i < 500; ++i) {
    EXPECT_EQ(back->records[i].kind, RawKind::kInputReport);
    EXPECT_EQ(back->records[i].stream, 2);
    ASSERT_FALSE(back->records[i].bytes.empty());
    EXPECT_EQ(static_cast<uint8_t>(back->records[i].bytes[0]), 0x25) << "lightcap report";
  }
  EXPECT_EQ(back->records.back().kind, RawKind::kDeviceLost);
}

}  // namespace
}  // namespace vrg
