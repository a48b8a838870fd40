#include "sim/episodes/preview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "image/png.h"
#include "image/text.h"

namespace vrg {

Status WriteTopDownSheet(const std::string& path, const SimModel& m,
                         const std::vector<std::vector<Vec3d>>& frames,
                         const std::vector<std::string>& captions, const std::string& title,
                         int tile_w, int columns) {
  if (frames.empty()) return Status::InvalidArgument(path + ": no frames to preview");
  const ClothSimOptions& o = m.options;
  const double sx = o.table_size_x_m, sz = o.table_size_z_m;
  const int tile_h = static_cast<int>(std::lround(tile_w * sz / sx));
  const int cols = std::min<int>(columns, static_cast<int>(frames.size()));
  const int rows = static_cast<int>((frames.size() + cols - 1) / cols);
  const int gap = 4, caption_h = TextLineHeight(1) + 6, header = 2 * TextLineHeight() + 10;
  const int width = std::max(cols * tile_w + (cols + 1) * gap, 560);
  const int height = header + rows * (tile_h + caption_h) + (rows + 1) * gap;
  RgbImage image(width, height, 40);
  std::vector<uint8_t>& rgb = image.rgb;
  DrawText(&image, gap, 4, title, {240, 240, 240});
  char legend[160];
  std::snprintf(legend, sizeof(legend),
                "the %.1f x %.1f m table seen from above; front panel green, back orange, "
                "brighter = higher",
                sx, sz);
  DrawText(&image, gap, 4 + TextLineHeight(), legend, {190, 190, 190});
  for (size_t f = 0; f < frames.size(); ++f) {
    const int ox = gap + static_cast<int>(f % cols) * (tile_w + gap);
    const int oy =
        header + gap + static_cast<int>(f / cols) * (tile_h + caption_h + gap) + caption_h;
    if (f < captions.size())
      DrawText(&image, ox, oy - caption_h + 2, captions[f], {240, 240, 240}, 1);
    std::vector<double> depth(static_cast<size_t>(tile_w) * tile_h, -INFINITY);
    for (int y = 0; y < tile_h; ++y) {
      for (int x = 0; x < tile_w; ++x) {
        uint8_t* p = &rgb[(static_cast<size_t>(oy + y) * width + ox + x) * 3];
        p[0] = 205, p[1] = 200, p[2] = 190;  // table
      }
    }
    const std::vector<Vec3d>& pos = frames[f];
    auto to_px = [&](const Vec3d& p) {
      return Vec2d((p.x / sx + 0.5) * tile_w, (p.z / sz + 0.5) * tile_h);
    };
    for (const auto& tri : m.garment.faces) {
      const Vec2d a = to_px(pos[tri[0]]), b = to_px(pos[tri[1]]), c = to_px(pos[tri[2]]);
      const double area = Cross(b - a, c - a);
      if (!std::isfinite(area) || std::abs(area) < 1e-9) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
      const int x1 = std::min(tile_w - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
      const int y1 = std::min(tile_h - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
      int back = 0;
      for (int32_t i : tri) back += m.garment.vertex_panel[i] == Panel::kBack;
      const double h = (pos[tri[0]].y + pos[tri[1]].y + pos[tri[2]].y) / 3 - o.table_top_m;
      const double shade = std::clamp(0.55 + h / 0.15, 0.45, 1.0);
      const uint8_t r = static_cast<uint8_t>((back >= 2 ? 240 : 60) * shade);
      const uint8_t g = static_cast<uint8_t>((back >= 2 ? 140 : 190) * shade);
      const uint8_t bl = static_cast<uint8_t>((back >= 2 ? 40 : 70) * shade);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const Vec2d p(x + 0.5, y + 0.5);
          const double w0 = Cross(b - a, p - a), w1 = Cross(c - b, p - b), w2 = Cross(a - c, p - c);
          const bool inside =
              area > 0 ? (w0 >= 0 && w1 >= 0 && w2 >= 0) : (w0 <= 0 && w1 <= 0 && w2 <= 0);
          if (!inside) continue;
          double& dd = depth[static_cast<size_t>(y) * tile_w + x];
          if (h < dd) continue;
          dd = h;
          uint8_t* px = &rgb[(static_cast<size_t>(oy + y) * width + ox + x) * 3];
          px[0] = r, px[1] = g, px[2] = bl;
        }
      }
    }
  }
  return WritePngRgb(path, width, height, rgb);
}

}  // namespace vrg
