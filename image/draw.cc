#include "image/draw.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cstdlib>

namespace vrg {

void DrawLine(RgbImage* image, int x0, int y0, int x1, int y1, const Rgb& colour, int dash) {
  const int64_t dx = int64_t{x1} - x0, dy = int64_t{y1} - y0;
  const int64_t n = std::max(std::abs(dx), std::abs(dy));
  for (int64_t i = 0; i <= n; ++i) {
    if (dash > 0 && (i / dash) % 2 == 1) continue;
    const int64_t x = n == 0 ? x0 : x0 + dx * i / n, y = n == 0 ? y0 : y0 + dy * i / n;
    if (x < 0 || y < 0 || x >= image->width || y >= image->height) continue;
    uint8_t* p = image->At(x, y);
    p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
  }
}

void FillRect(RgbImage* image, int x0, int y0, int x1, int y1, const Rgb& colour) {
  for (int y = std::max(0, y0); y < std::min(image->height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image->width, x1); ++x) {
      uint8_t* p = image->At(x, y);
      p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
    }
  }
}

int TextWidth(const std::string& text, int scale) {
  std::string copy = text;
  for (char& c : copy) {
    if (c < 32 || c > 126) c = '?';
  }
  return stb_easy_font_width(copy.data()) * scale;
}

}  // namespace vrg
