// The Vive-family device configuration (as Monado's and OpenHMD's vive_read_config): feature
// report 0x10
// resets the read pointer, then reports 0x11 ([0x11, length 0..62, payload...]) deliver a zlib
// stream chunk by chunk until a chunk of length 0; inflated, it is a JSON document with the IMU
// calibration, the photodiode geometry and the model and serial numbers. Pure functions over
// bytes; the device procedure (which reports, retries) lives with the drivers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/status.h"
#include "core/vec.h"

namespace vrg {

constexpr size_t kViveConfigMaxCompressed = 16 * 1024;  // Monado's cap
constexpr size_t kViveConfigMaxJson = 64 * 1024;

// Collects 0x11 chunks. Errors name the chunk and the byte ("chunk 3, byte 1: length 70 > 62").
class ViveConfigReader {
 public:
  Status AddChunk(std::string_view report);
  bool done() const { return done_; }
  int chunks() const { return chunks_; }
  const std::string& compressed() const { return compressed_; }

 private:
  std::string compressed_;
  int chunks_ = 0;
  bool done_ = false;
};

// Inflates the zlib stream (at most kViveConfigMaxJson bytes out).
StatusOr<std::string> InflateViveConfig(std::string_view compressed);

struct ViveConfig {
  std::string model_number, serial, device_class;  // "" when absent
  Vec3d acc_scale{1, 1, 1}, acc_bias{0, 0, 0};     // as in the JSON (top level or under "imu")
  Vec3d gyro_scale{1, 1, 1}, gyro_bias{0, 0, 0};
  int photodiodes = 0;  // lighthouse_config.modelPoints
};

// Parses the inflated JSON; errors name the key. Unknown model numbers are accepted.
StatusOr<ViveConfig> ParseViveConfig(const std::string& json);

}  // namespace vrg
