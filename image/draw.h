// Lines and rectangles on 8-bit RGB images (RgbImage, image/text.h), clipped to the image: what
// plots and contact sheets draw their axes, ticks and frames with.
#pragma once

#include <array>
#include <cstdint>

#include "image/text.h"

namespace vrg {

using Rgb = std::array<uint8_t, 3>;

// Every pixel of the segment (x0, y0)-(x1, y1) inside the image (it steps along the whole
// segment: keep it near the image); `dash` > 0 draws `dash` pixels, skips `dash`.
void DrawLine(RgbImage* image, int x0, int y0, int x1, int y1, const Rgb& colour, int dash = 0);
// The filled rectangle [x0, x1) x [y0, y1).
void FillRect(RgbImage* image, int x0, int y0, int x1, int y1, const Rgb& colour);
// The pixel width of `text` on one line at `scale` (DrawText's font).
int TextWidth(const std::string& text, int scale = 2);

}  // namespace vrg
