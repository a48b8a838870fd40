#include "image/text.h"

#include <algorithm>
#include <cmath>

#define STB_EASY_FONT_IMPLEMENTATION
#include <stb_easy_font.h>

namespace vrg {

int TextLineHeight(int scale) { return 12 * scale; }

void DrawText(RgbImage* image, int x, int y, const std::string& text,
              const std::array<uint8_t, 3>& colour, int scale) {
  // stb_easy_font emits 4 vertices of 16 bytes (x, y, z floats and a colour) per quad, at most 11
  // quads a glyph; it indexes its glyph table without a range check, so anything outside printable
  // ASCII (text may come from a file) becomes '?'.
  std::vector<char> buffer(704 * text.size() + 64);
  std::string copy = text;
  for (char& c : copy) {
    if (c != '\n' && (c < 32 || c > 126)) c = '?';
  }
  const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  const float* v = reinterpret_cast<const float*>(buffer.data());
  for (int q = 0; q < quads; ++q) {
    const float* c = v + q * 16;  // 4 vertices of 4 floats
    const int x0 = x + static_cast<int>(std::lround(c[0] * scale));
    const int y0 = y + static_cast<int>(std::lround(c[1] * scale));
    const int x1 = x + static_cast<int>(std::lround(c[8] * scale));
    const int y1 = y + static_cast<int>(std::lround(c[9] * scale));
    for (int py = std::max(0, y0); py < std::min(image->height, y1); ++py) {
      for (int px = std::max(0, x0); px < std::min(image->width, x1); ++px) {
        uint8_t* p = image->At(px, py);
        p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
      }
    }
  }
}

}  // namespace vrg
