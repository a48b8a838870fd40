// Labels on 8-bit RGB images: stb_easy_font's built-in bitmap-style font (ASCII 32-126, no font
// file), drawn as filled quads, each font unit `scale` pixels. The only place that includes stb.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vrg {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // rows top to bottom, width * height * 3
  RgbImage(int w, int h, uint8_t grey) : width(w), height(h), rgb(size_t(w) * h * 3, grey) {}
  uint8_t* At(int x, int y) { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

// Draws `text` with its top-left corner at pixel (x, y); '\n' starts a new line, characters
// outside printable ASCII are drawn as '?'. Clipped to the image.
void DrawText(RgbImage* image, int x, int y, const std::string& text,
              const std::array<uint8_t, 3>& colour, int scale = 2);
// The pixel height of one line of text at `scale`.
int TextLineHeight(int scale = 2);

}  // namespace vrg
