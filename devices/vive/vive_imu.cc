#include "devices/vive/vive_imu.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vrg {

StatusOr<std::array<ViveImuRawSample, 3>> ParseViveImuReport(std::string_view r) {
  if (r.size() != kViveImuReportSize)
    return Status::DataLoss("byte 0: IMU report has " + std::to_string(r.size()) +
                            " bytes, expected 52");
  if (static_cast<uint8_t>(r[0]) != 0x20)
    return Status::DataLoss("byte 0: report id " + std::to_string(static_cast<uint8_t>(r[0])) +
                            ", expected 0x20");
  std::array<ViveImuRawSample, 3> s;
  for (int k = 0; k < 3; ++k) {
    const char* p = r.data() + 1 + 17 * k;
    std::memcpy(s[k].accel.data(), p, 6);
    std::memcpy(s[k].gyro.data(), p + 6, 6);
    std::memcpy(&s[k].ticks, p + 12, 4);
    s[k].seq = static_cast<uint8_t>(p[16]);
  }
  return s;
}

Status ViveImuDecoder::Add(std::string_view report, std::vector<ViveImuSample>* out) {
  VRG_ASSIGN_OR_RETURN(const auto s, ParseViveImuReport(report));
  // The slots are written round-robin: order them by sequence number relative to the newest.
  std::array<int, 3> order = {0, 1, 2};
  const uint8_t newest = std::max({s[0].seq, s[1].seq, s[2].seq}, [&](uint8_t a, uint8_t b) {
    return static_cast<uint8_t>(b - a) < 128;  // a before b (mod 256)
  });
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return static_cast<uint8_t>(newest - s[a].seq) > static_cast<uint8_t>(newest - s[b].seq);
  });
  bool any = false;
  for (int i : order) {
    const ViveImuRawSample& x = s[i];
    if (started_) {
      const uint8_t ahead = static_cast<uint8_t>(x.seq - last_seq_);
      const uint32_t dt = static_cast<uint32_t>(x.ticks - last_ticks_);  // unsigned wrap-around
      // Sequence numbers wrap every 256 samples, so after a long drop (a full ring, a USB stall)
      // a newer sample can look older by them; its clock cannot: ahead of the last sample by
      // more than 128 sample spacings (and by less than half the 32-bit range, 44.7 s) is newer.
      const bool newer_by_clock =
          spacing_ > 0 && dt < 0x80000000u && dt > 128 * static_cast<uint64_t>(spacing_);
      if (!newer_by_clock && (ahead == 0 || ahead >= 128)) continue;  // seen (or older)
      lost_ += newer_by_clock
                   ? std::max<int64_t>(0, std::llround(static_cast<double>(dt) / spacing_) - 1)
                   : ahead - 1;
      if (ahead == 1 && dt > 0 && dt < 0x80000000u) spacing_ = dt;  // consecutive samples
      ticks64_ += dt;
    } else {
      started_ = true;
      ticks64_ = x.ticks;
    }
    last_seq_ = x.seq;
    last_ticks_ = x.ticks;
    ViveImuSample o;
    o.device_ns = static_cast<int64_t>(static_cast<double>(ticks64_) * (1e9 / kViveTicksPerSecond));
    o.raw = x;
    out->push_back(o);
    any = true;
  }
  if (!any) ++duplicates_;
  return Status::Ok();
}

StatusOr<double> ViveAccelRangeG(int index) {
  if (index < 0 || index > 4)
    return Status::DataLoss("IMU range: accel index " + std::to_string(index) + " > 4");
  return 2.0 * (1 << index);
}

StatusOr<double> ViveGyroRangeDps(int index) {
  if (index < 0 || index > 4)
    return Status::DataLoss("IMU range: gyro index " + std::to_string(index) + " > 4");
  return 250.0 * (1 << index);
}

}  // namespace vrg
