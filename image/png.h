// 8-bit and 16-bit PNG files, written atomically (a temporary file beside the target, then a
// rename), with missing parent directories created. The only place that includes libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

// An 8-bit RGB image (rows top to bottom, `rgb` = H * W * 3 bytes) as PNG.
Status WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
// 8-bit grey (channels 1) or RGB (3), rows top to bottom.
Status WritePng(const std::string& path, int width, int height, int channels,
                const uint8_t* pixels);
// 16-bit grey (e.g. depth in millimetres), rows top to bottom.
Status WritePngGrey16(const std::string& path, int width, int height, const uint16_t* pixels);

}  // namespace vrg
