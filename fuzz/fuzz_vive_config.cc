// libFuzzer target: the Vive configuration path (devices/vive/vive_config.h): the input split into
// 0x11 chunks by its own length bytes, then inflated and parsed; and the input inflated directly.
#include <cstdint>
#include <string>

#include "devices/vive/vive_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  vrg::ViveConfigReader reader;
  for (size_t at = 0; at + 2 <= size && !reader.done();) {
    const size_t n = 2 + static_cast<uint8_t>(all[at + 1]);
    if (!reader.AddChunk(all.substr(at, n)).ok()) break;
    at += n;
  }
  for (const std::string& z : {reader.compressed(), all}) {
    vrg::StatusOr<std::string> json = vrg::InflateViveConfig(z);
    if (json.ok()) (void)vrg::ParseViveConfig(*json);
  }
  (void)vrg::ParseViveConfig(all);
  return 0;
}
