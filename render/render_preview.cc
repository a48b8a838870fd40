#include "render/render_preview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/time.h"
#include "image/draw.h"
#include "image/png.h"
#include "recording/recording_json.h"

namespace vrg {
namespace {

constexpr Rgb kMaskColours[5] = {
    {0, 0, 0}, {60, 200, 60}, {170, 160, 140}, {80, 120, 230}, {230, 80, 80}};
constexpr const char* kMaskNames[5] = {"background", "garment", "table", "left hand", "right hand"};

// The table area the garment covers seen from above (m^2): occupied 3 cm cells of its vertices.
double SpreadArea(const std::vector<Vec3f>& positions) {
  constexpr double kCell = 0.03;
  std::vector<int64_t> cells;
  cells.reserve(positions.size());
  for (const Vec3f& p : positions) {
    const int64_t x = static_cast<int64_t>(std::floor(p.x / kCell)),
                  z = static_cast<int64_t>(std::floor(p.z / kCell));
    cells.push_back(static_cast<int64_t>((static_cast<uint64_t>(x) << 32) ^
                                         (static_cast<uint64_t>(z) & 0xffffffffu)));
  }
  std::sort(cells.begin(), cells.end());
  return kCell * kCell *
         static_cast<double>(std::unique(cells.begin(), cells.end()) - cells.begin());
}

// One view's four half-resolution tiles at (ox, oy).
// One view's four tiles; depth is grey over [dmin, dmax], the range over every view.
void DrawViewRow(const ViewImages& img, int ox, int oy, int w, int h, RgbImage* sheet, float dmin,
                 float dmax) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t src = static_cast<size_t>(2 * y) * img.width + 2 * x;
      uint8_t* out[4] = {sheet->At(ox + x, oy + y), sheet->At(ox + w + x, oy + y),
                         sheet->At(ox + 2 * w + x, oy + y), sheet->At(ox + 3 * w + x, oy + y)};
      for (int c = 0; c < 3; ++c) out[0][c] = img.rgb[3 * src + c];
      const float d = img.depth[src];
      const uint8_t g =
          d > 0 && dmax > dmin ? static_cast<uint8_t>(255 - 200 * (d - dmin) / (dmax - dmin)) : 0;
      out[1][0] = out[1][1] = out[1][2] = g;
      for (int c = 0; c < 3; ++c) out[2][c] = kMaskColours[std::min<int>(img.mask[src], 4)][c];
      const Vec3f nocs = img.Nocs(src);
      for (int c = 0; c < 3; ++c) {
        const float n = nocs[c];
        out[3][c] =
            std::isfinite(n) ? static_cast<uint8_t>(std::lround(std::clamp(n, 0.f, 1.f) * 255)) : 0;
      }
    }
  }
}

}  // namespace

StatusOr<PreviewPick> ChoosePreviewFrame(const RecordingReader& reader,
                                         const std::vector<int64_t>& selected, int64_t requested) {
  if (selected.empty()) return Status::InvalidArgument(reader.path() + ": no frames to preview");
  PreviewPick pick;
  if (requested >= 0) pick.k = std::min<int64_t>(requested, selected.size() - 1);
  double best = -1;
  std::string phase;
  size_t next = 0;  // the next selected frame
  int64_t position = 0;
  const int64_t t0 = reader.header().monotonic_anchor_ns;
  VRG_RETURN_IF_ERROR(reader.ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (!f) return Status::Ok();
    for (const std::string& name : PhaseNames(f->events_json)) phase = name;
    if (next < selected.size() && selected[next] == position) {
      const bool take =
          requested >= 0 ? static_cast<int64_t>(next) == pick.k : SpreadArea(f->positions) > best;
      if (take) {
        if (requested < 0) best = SpreadArea(f->positions), pick.k = static_cast<int64_t>(next);
        pick.frame = f->index;
        pick.time_s = NsToSeconds(f->time_ns - t0);
        pick.phase = phase;
      }
      ++next;
    }
    ++position;
    return Status::Ok();
  }));
  return pick;
}

Status WritePreviewSheet(const std::string& path, const std::vector<ViewImages>& views,
                         const std::vector<Camera>& cameras, const std::string& episode_id,
                         const PreviewPick& pick, int64_t frames) {
  if (views.empty()) return Status::Ok();
  const int w = views[0].width / 2, h = views[0].height / 2;
  const int label_w = 70, header = 2 * TextLineHeight() + 30, footer = 2 * TextLineHeight(1) + 12;
  RgbImage sheet(label_w + 4 * w, header + static_cast<int>(views.size()) * h + footer, 40);
  const Rgb white{240, 240, 240}, grey{190, 190, 190};
  char title[256];
  std::snprintf(title, sizeof(title), "%s: frame %lld of %lld (recording frame %lld, %.2f s)%s%s",
                episode_id.c_str(), static_cast<long long>(pick.k), static_cast<long long>(frames),
                static_cast<long long>(pick.frame), pick.time_s, pick.phase.empty() ? "" : ", ",
                pick.phase.c_str());
  DrawText(&sheet, 6, 4, title, white);
  const char* columns[4] = {"RGB", "depth (near white, far dark)", "mask", "NOCS as RGB (x, y, z)"};
  for (int c = 0; c < 4; ++c)
    DrawText(&sheet, label_w + c * w + 4, header - 16, columns[c], white, 1);
  float dmin = INFINITY, dmax = 0;
  for (const ViewImages& view : views) {
    for (float d : view.depth)
      if (d > 0) dmin = std::min(dmin, d), dmax = std::max(dmax, d);
  }
  for (size_t v = 0; v < views.size(); ++v) {
    const int oy = header + static_cast<int>(v) * h;
    DrawViewRow(views[v], label_w, oy, w, h, &sheet, dmin, dmax);
    DrawText(&sheet, 6, oy + h / 2 - 6, v < cameras.size() ? cameras[v].name : "view", white);
  }
  const int fy = header + static_cast<int>(views.size()) * h + 6;
  char depth[96];
  std::snprintf(depth, sizeof(depth), "depth: z in metres, %.2f to %.2f m; black = no hit",
                std::isfinite(dmin) ? dmin : 0.f, dmax);
  DrawText(&sheet, 6, fy, depth, grey, 1);
  int x = 6;
  DrawText(&sheet, x, fy + TextLineHeight(1) + 2, "mask:", grey, 1);
  x += TextWidth("mask: ", 1);
  for (int m = 0; m < 5; ++m) {
    FillRect(&sheet, x, fy + TextLineHeight(1) + 3, x + 10, fy + TextLineHeight(1) + 11,
             kMaskColours[m]);
    DrawText(&sheet, x + 13, fy + TextLineHeight(1) + 2, kMaskNames[m], grey, 1);
    x += 13 + TextWidth(kMaskNames[m], 1) + 10;
  }
  return WritePngRgb(path, sheet.width, sheet.height, sheet.rgb);
}

}  // namespace vrg
