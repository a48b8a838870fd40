#include "sim/episodes/preview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "image/draw.h"
#include "image/png.h"

namespace vrg {

namespace {

// A tile: its top-left pixel and size. The table seen from above and the garment's triangles on
// it, the highest one in front at each pixel.
struct Tile {
  int ox, oy, w, h;
};

void DrawTopDown(const SimModel& m, const std::vector<Vec3d>& pos, const Tile& t, RgbImage* image) {
  const ClothSimOptions& o = m.options;
  const double sx = o.table_size_x_m, sz = o.table_size_z_m;
  FillRect(image, t.ox, t.oy, t.ox + t.w, t.oy + t.h, {205, 200, 190});  // the table
  std::vector<double> depth(static_cast<size_t>(t.w) * t.h, -INFINITY);
  auto to_px = [&](const Vec3d& p) {
    return Vec2d((p.x / sx + 0.5) * t.w, (p.z / sz + 0.5) * t.h);
  };
  for (const auto& tri : m.garment.faces) {
    const Vec2d a = to_px(pos[tri[0]]), b = to_px(pos[tri[1]]), c = to_px(pos[tri[2]]);
    const double area = Cross(b - a, c - a);
    if (!std::isfinite(area) || std::abs(area) < 1e-9) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(t.w - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(t.h - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    int back = 0;
    for (int32_t i : tri) back += m.garment.vertex_panel[i] == Panel::kBack;
    const double h = (pos[tri[0]].y + pos[tri[1]].y + pos[tri[2]].y) / 3 - o.table_top_m;
    const double shade = std::clamp(0.55 + h / 0.15, 0.45, 1.0);
    const Rgb colour = {static_cast<uint8_t>((back >= 2 ? 240 : 60) * shade),
                        static_cast<uint8_t>((back >= 2 ? 140 : 190) * shade),
                        static_cast<uint8_t>((back >= 2 ? 40 : 70) * shade)};
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2d p(x + 0.5, y + 0.5);
        const double w0 = Cross(b - a, p - a), w1 = Cross(c - b, p - b), w2 = Cross(a - c, p - c);
        const bool inside =
            area > 0 ? (w0 >= 0 && w1 >= 0 && w2 >= 0) : (w0 <= 0 && w1 <= 0 && w2 <= 0);
        double& dd = depth[static_cast<size_t>(y) * t.w + x];
        if (!inside || h < dd) continue;
        dd = h;
        uint8_t* px = image->At(t.ox + x, t.oy + y);
        px[0] = colour[0], px[1] = colour[1], px[2] = colour[2];
      }
    }
  }
}

}  // namespace

Status WriteTopDownSheet(const std::string& path, const SimModel& m,
                         const std::vector<std::vector<Vec3d>>& frames,
                         const std::vector<std::string>& captions, const std::string& title,
                         int tile_w, int columns) {
  if (frames.empty()) return Status::InvalidArgument(path + ": no frames to preview");
  const double sx = m.options.table_size_x_m, sz = m.options.table_size_z_m;
  const int tile_h = static_cast<int>(std::lround(tile_w * sz / sx));
  const int cols = std::min<int>(columns, static_cast<int>(frames.size()));
  const int rows = static_cast<int>((frames.size() + cols - 1) / cols);
  const int gap = 4, caption_h = TextLineHeight(1) + 6, header = 2 * TextLineHeight() + 10;
  RgbImage image(std::max(cols * tile_w + (cols + 1) * gap, 560),
                 header + rows * (tile_h + caption_h) + (rows + 1) * gap, 40);
  DrawText(&image, gap, 4, title, {240, 240, 240});
  char legend[160];
  std::snprintf(legend, sizeof(legend),
                "the %.1f x %.1f m table seen from above; front panel green, back orange, "
                "brighter = higher",
                sx, sz);
  DrawText(&image, gap, 4 + TextLineHeight(), legend, {190, 190, 190});
  for (size_t f = 0; f < frames.size(); ++f) {
    const Tile t{gap + static_cast<int>(f % cols) * (tile_w + gap),
                 header + gap + static_cast<int>(f / cols) * (tile_h + caption_h + gap) + caption_h,
                 tile_w, tile_h};
    if (f < captions.size())
      DrawText(&image, t.ox, t.oy - caption_h + 2, captions[f], {240, 240, 240}, 1);
    DrawTopDown(m, frames[f], t, &image);
  }
  return WritePngRgb(path, image.width, image.height, image.rgb);
}

}  // namespace vrg
