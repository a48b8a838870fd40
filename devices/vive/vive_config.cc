#include "devices/vive/vive_config.h"

#include <zlib.h>

#include <nlohmann/json.hpp>

namespace vrg {

Status ViveConfigReader::AddChunk(std::string_view r) {
  const std::string where = "config chunk " + std::to_string(chunks_);
  if (done_) return Status::DataLoss(where + ": after the final (empty) chunk");
  if (r.size() < 2) return Status::DataLoss(where + ": " + std::to_string(r.size()) + " bytes");
  if (static_cast<uint8_t>(r[0]) != 0x11) {
    return Status::DataLoss(where + ", byte 0: report id " +
                            std::to_string(static_cast<uint8_t>(r[0])) + ", expected 0x11");
  }
  const size_t length = static_cast<uint8_t>(r[1]);
  if (length > 62 || 2 + length > r.size()) {
    return Status::DataLoss(where + ", byte 1: length " + std::to_string(length) +
                            (length > 62 ? " > 62" : " exceeds the report"));
  }
  ++chunks_;
  if (length == 0) {
    done_ = true;
    return Status::Ok();
  }
  if (compressed_.size() + length > kViveConfigMaxCompressed) {
    return Status::DataLoss(where + ": more than " + std::to_string(kViveConfigMaxCompressed) +
                            " compressed bytes");
  }
  compressed_.append(r.data() + 2, length);
  return Status::Ok();
}

StatusOr<std::string> InflateViveConfig(std::string_view compressed) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return Status::Internal("config: inflateInit failed");
  std::string out(kViveConfigMaxJson, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  z.avail_in = static_cast<uInt>(compressed.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const size_t produced = out.size() - z.avail_out;
  const size_t consumed = compressed.size() - z.avail_in;
  inflateEnd(&z);
  if (rc == Z_BUF_ERROR && z.avail_out == 0) {
    return Status::DataLoss("config: inflates to more than " + std::to_string(kViveConfigMaxJson) +
                            " bytes");
  }
  if (rc != Z_STREAM_END) {
    return Status::DataLoss("config: not a complete zlib stream (zlib error " + std::to_string(rc) +
                            " at compressed byte " + std::to_string(consumed) + ")");
  }
  out.resize(produced);
  return out;
}

StatusOr<ViveConfig> ParseViveConfig(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::DataLoss("config: the inflated data is not a JSON object");
  }
  ViveConfig c;
  auto str = [&](const char* key, std::string* out) {
    if (j.contains(key) && j[key].is_string()) *out = j[key].get<std::string>();
  };
  str("model_number", &c.model_number);
  str("device_serial_number", &c.serial);
  str("device_class", &c.device_class);
  // The HMD keeps the IMU calibration at the top level, trackers under "imu".
  const nlohmann::json& imu = j.contains("imu") && j["imu"].is_object() ? j["imu"] : j;
  auto vec = [&](const char* key, Vec3d* out) -> Status {
    if (!imu.contains(key)) return Status::Ok();
    const nlohmann::json& v = imu[key];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      return Status::DataLoss(std::string("config: field '") + key + "': expected 3 numbers");
    }
    *out = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    return Status::Ok();
  };
  VRG_RETURN_IF_ERROR(vec("acc_scale", &c.acc_scale));
  VRG_RETURN_IF_ERROR(vec("acc_bias", &c.acc_bias));
  VRG_RETURN_IF_ERROR(vec("gyro_scale", &c.gyro_scale));
  VRG_RETURN_IF_ERROR(vec("gyro_bias", &c.gyro_bias));
  if (j.contains("lighthouse_config") && j["lighthouse_config"].is_object() &&
      j["lighthouse_config"].contains("modelPoints") &&
      j["lighthouse_config"]["modelPoints"].is_array()) {
    c.photodiodes = static_cast<int>(j["lighthouse_config"]["modelPoints"].size());
  }
  return c;
}

}  // namespace vrg
