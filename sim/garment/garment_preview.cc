#include "sim/garment/garment_preview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "image/png.h"
#include "image/text.h"
#include "sim/model/garment_types.h"

namespace vrg {
namespace {

// An orthographic view: image right, image up and towards the viewer, in the canonical frame.
struct View {
  const char* name;
  Vec3d right, up, toward;
};

constexpr View kFront{"front", {1, 0, 0}, {0, 0, 1}, {0, -1, 0}};
constexpr View kLeft{"left side", {0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
constexpr View kTop{"top", {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

struct Tile {
  int x0, y0, size;
  double scale;  // pixels per metre
  Vec3d centre;  // canonical point at the tile's centre
};

void DrawMesh(const std::vector<Vec3f>& x, const GarmentAsset& g, const View& view,
              const Tile& tile, RgbImage* image) {
  std::vector<double> depth(static_cast<size_t>(tile.size) * tile.size, -INFINITY);
  auto project = [&](const Vec3f& p) {
    const Vec3d q = ToDouble(p) - tile.centre;
    return Vec3d(tile.size / 2.0 + Dot(q, view.right) * tile.scale,
                 tile.size / 2.0 - Dot(q, view.up) * tile.scale, Dot(q, view.toward));
  };
  for (const auto& f : g.faces) {
    const Vec3d a = project(x[f[0]]), b = project(x[f[1]]), c = project(x[f[2]]);
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (!(std::abs(area) > 1e-12)) continue;
    const Vec3d n = Normalized(Cross(ToDouble(x[f[1]] - x[f[0]]), ToDouble(x[f[2]] - x[f[0]])));
    const double shade = 0.35 + 0.65 * std::abs(Dot(n, view.toward));
    Vec3d colour;
    for (int32_t v : f) colour += ToDouble(g.nocs[v]) / 3.0;
    const int px0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int px1 = std::min(tile.size - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int py0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int py1 = std::min(tile.size - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int py = py0; py <= py1; ++py) {
      for (int px = px0; px <= px1; ++px) {
        const double u = px + 0.5, v = py + 0.5;
        const double w0 = ((c.x - b.x) * (v - b.y) - (c.y - b.y) * (u - b.x)) / area;
        const double w1 = ((a.x - c.x) * (v - c.y) - (a.y - c.y) * (u - c.x)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z + w1 * b.z + w2 * c.z;
        double& d = depth[static_cast<size_t>(py) * tile.size + px];
        if (z <= d) continue;
        d = z;
        uint8_t* p = image->At(tile.x0 + px, tile.y0 + py);
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<uint8_t>(std::clamp(255.0 * shade * colour[k], 0.0, 255.0));
      }
    }
  }
}

Box3d Bounds(const std::vector<Vec3f>& x) {
  Box3d b;
  for (const Vec3f& p : x) b.Extend(ToDouble(p));
  return b;
}

std::string Extent(const Box3d& b) {
  char s[96];
  std::snprintf(s, sizeof(s), "%.2f x %.2f x %.2f m", b.max.x - b.min.x, b.max.y - b.min.y,
                b.max.z - b.min.z);
  return s;
}

}  // namespace

Status WriteGarmentPreview(const std::string& path, const GarmentAsset& g, int tile_pixels) {
  if (g.vertex_count() == 0) return Status::InvalidArgument(path + ": garment has no vertices");
  const std::vector<Vec3f>& worn = g.worn_positions.empty() ? g.rest_positions : g.worn_positions;
  const Box3d flat_box = Bounds(g.rest_positions), worn_box = Bounds(worn);
  auto longest = [](const Box3d& b) {
    return std::max({b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z});
  };
  const double scale = 0.9 * tile_pixels / std::max(longest(flat_box), longest(worn_box));
  const int gap = 8, header = 3 * TextLineHeight() + 8, label = TextLineHeight() + 6;
  RgbImage image(4 * tile_pixels + 5 * gap, header + label + tile_pixels + gap, 250);
  const struct {
    const std::vector<Vec3f>* x;
    const View* view;
    const Box3d* box;
    std::string title;
  } tiles[] = {{&g.rest_positions, &kFront, &flat_box, "flat pattern, front"},
               {&worn, &kFront, &worn_box, "worn, front"},
               {&worn, &kLeft, &worn_box, "worn, wearer's left"},
               {&worn, &kTop, &worn_box, "worn, top (back up)"}};
  for (int i = 0; i < 4; ++i) {
    const Tile t{gap + i * (tile_pixels + gap), header + label, tile_pixels, scale,
                 (tiles[i].box->min + tiles[i].box->max) * 0.5};
    for (int y = 0; y < t.size; ++y)
      for (int x = 0; x < t.size; ++x) {
        uint8_t* p = image.At(t.x0 + x, t.y0 + y);
        p[0] = p[1] = p[2] = 225;
      }
    DrawMesh(*tiles[i].x, g, *tiles[i].view, t, &image);
    DrawText(&image, t.x0, header, tiles[i].title, {30, 30, 30});
  }
  std::string title = std::string(CategoryName(g.category)) + " (" + g.source;
  if (g.seed) title += ", seed " + std::to_string(*g.seed);
  title += "), " + std::to_string(g.vertex_count()) + " vertices";
  DrawText(&image, gap, 4, title, {0, 0, 0});
  DrawText(&image, gap, 4 + TextLineHeight(),
           "flat " + Extent(flat_box) + "; worn " + Extent(worn_box) +
               (g.worn_positions.empty() ? " (no worn shape: flat NOCS)" : ""),
           {0, 0, 0});
  DrawText(&image, gap, 4 + 2 * TextLineHeight(),
           "colour = NOCS (red x = wearer's left, green y = back, blue z = up); 1 px = " +
               std::to_string(static_cast<int>(std::lround(1000 / scale))) + " mm",
           {60, 60, 60});
  return WritePngRgb(path, image.width, image.height, image.rgb);
}

}  // namespace vrg
