// libFuzzer target: rig and lights JSON (render/render_config.h) as `render --rig/--lights` read
// them: the first byte picks which, the rest is the file's text.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "render/render_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const nlohmann::json j = nlohmann::json::parse(data + 1, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  if (data[0] & 1) {
    auto rig = vrg::ParseRig(j, "fuzz_rig.json");
    if (rig.ok()) {
      for (uint64_t key : {0ull, 1ull, 12345ull})
        (void)vrg::ResolveCameras(*rig, key, vrg::Vec3d(0, 0.8, 0));
    }
  } else {
    (void)vrg::ParseLights(j, "fuzz_lights.json");
  }
  return 0;
}
