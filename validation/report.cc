#include "validation/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "image/draw.h"
#include "image/png.h"

namespace vrg {

nlohmann::json ValidationReportJson(const ValidationReport& r, const ValidateOptions& o) {
  nlohmann::json cats = nlohmann::json::object();
  for (const auto& [name, c] : r.categories) {
    cats[name] = {
        {"task", r.task},
        {"frames", c.frames},
        {"videos", c.videos},
        {"A3cm", c.accuracy[0]},
        {"A5cm", c.accuracy[1]},
        {"A8cm", c.accuracy[2]},
        {"A10cm", c.accuracy[3]},
        {"A15cm", c.accuracy[4]},
        {"D_corr_cm", 100 * c.d_corr_m},
        {"D_chamf_cm", 100 * c.d_chamf_m},
        {"D_nocs", c.d_nocs},
        {"fps", c.fps},
        {"by_task",
         [&] {
           nlohmann::json t = nlohmann::json::object();
           for (const auto& [task, m] : c.by_task) {
             t[task] = {{"frames", m.frames},
                        {"videos", m.videos},
                        {"A3cm", m.accuracy[0]},
                        {"A5cm", m.accuracy[1]},
                        {"A8cm", m.accuracy[2]},
                        {"A10cm", m.accuracy[3]},
                        {"A15cm", m.accuracy[4]},
                        {"D_corr_cm", 100 * m.d_corr_m},
                        {"D_chamf_cm", 100 * m.d_chamf_m},
                        {"D_nocs", m.d_nocs}};
           }
           return t;
         }()},
        {"d_corr_cm_per_video",
         [&] {
           nlohmann::json v = nlohmann::json::array();
           for (const auto& d : c.d_corr_per_video) {
             nlohmann::json row = nlohmann::json::array();
             for (double x : d)
               row.push_back(std::isfinite(x) ? nlohmann::json(100 * x) : nlohmann::json(nullptr));
             v.push_back(row);
           }
           return v;
         }()},
        {"integrity",
         {{"point_mesh_mm_mean", c.point_mesh_mm_mean},
          {"point_mesh_mm_max", c.point_mesh_mm_max},
          {"nocs_error_mean", c.nocs_error_mean},
          {"bad_grip_ids", c.bad_grip_ids}}}};
  }
  return {{"split", o.split}, {"tracker", o.tracker}, {"task", r.task}, {"categories", cats}};
}

std::string ValidationReportMarkdown(const ValidationReport& r, const ValidateOptions& o) {
  std::string s =
      "# Validation: " + r.task + ", split " + o.split + ", tracker " + o.tracker + "\n\n";
  s += "| category | frames | A3cm | A5cm | A8cm | A10cm | A15cm | D_corr (cm) | D_chamf (cm) | "
       "D_nocs | tracker fps |\n";
  s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  char buf[512];
  for (const auto& [name, c] : r.categories) {
    std::snprintf(buf, sizeof(buf),
                  "| %s | %lld | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.4f | %.0f |\n",
                  name.c_str(), static_cast<long long>(c.frames), c.accuracy[0], c.accuracy[1],
                  c.accuracy[2], c.accuracy[3], c.accuracy[4], 100 * c.d_corr_m, 100 * c.d_chamf_m,
                  c.d_nocs, c.fps);
    s += buf;
  }
  // The paper's Table 1 layout, a row per task and category, when the dataset mixes tasks.
  std::set<std::string> task_names;
  for (const auto& [name, c] : r.categories)
    for (const auto& [task, m] : c.by_task) task_names.insert(task);
  if (task_names.size() > 1) {
    s += "\nPer task:\n\n| task | category | frames | A3cm | A5cm | A8cm | A10cm | A15cm | "
         "D_corr (cm) | D_chamf (cm) | D_nocs |\n";
    s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const std::string& task : task_names) {
      for (const auto& [name, c] : r.categories) {
        const auto it = c.by_task.find(task);
        if (it == c.by_task.end()) continue;
        const TaskMetrics& m = it->second;
        std::snprintf(
            buf, sizeof(buf),
            "| %s | %s | %lld | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.4f |\n",
            task.c_str(), name.c_str(), static_cast<long long>(m.frames), m.accuracy[0],
            m.accuracy[1], m.accuracy[2], m.accuracy[3], m.accuracy[4], 100 * m.d_corr_m,
            100 * m.d_chamf_m, m.d_nocs);
        s += buf;
      }
    }
  }
  s += "\nData integrity (every 20th input point of every evaluated frame):\n\n";
  s += "| category | point to GT mesh, mean (mm) | max (mm) | NOCS vs mesh NOCS, mean | grasped "
       "ids out of range |\n";
  s += "| --- | --- | --- | --- | --- |\n";
  for (const auto& [name, c] : r.categories) {
    std::snprintf(buf, sizeof(buf), "| %s | %.2f | %.2f | %.4f | %lld |\n", name.c_str(),
                  c.point_mesh_mm_mean, c.point_mesh_mm_max, c.nocs_error_mean,
                  static_cast<long long>(c.bad_grip_ids));
    s += buf;
  }
  return s;
}

namespace {

constexpr Rgb kBlack{0, 0, 0}, kGrey{150, 150, 150}, kLight{235, 235, 235};
constexpr Rgb kPalette[8] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                             {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {23, 190, 207}};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `ticks` ticks over `range`.
double TickStep(double range, int ticks) {
  const double raw = range / ticks, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string FormatTick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), v == std::floor(v) ? "%.0f" : "%.1f", v);
  return buf;
}

struct PlotArea {
  int left, top, right, bottom;  // pixels
  double xmax, ymax_cm;
  int X(double frame) const { return left + int(std::lround((right - left) * frame / xmax)); }
  int Y(double cm) const { return bottom - int(std::lround((bottom - top) * cm / ymax_cm)); }
};

void DrawAxes(RgbImage* img, const PlotArea& a) {
  const double ystep = TickStep(a.ymax_cm, 6);
  for (double cm = 0; cm <= a.ymax_cm + 1e-9; cm += ystep) {
    DrawLine(img, a.left, a.Y(cm), a.right, a.Y(cm), kLight);
    DrawLine(img, a.left - 4, a.Y(cm), a.left, a.Y(cm), kBlack);
    const std::string t = FormatTick(cm);
    DrawText(img, a.left - 8 - TextWidth(t, 1), a.Y(cm) - 4, t, kBlack, 1);
  }
  const double xstep = TickStep(a.xmax, 8);
  for (double f = 0; f <= a.xmax + 1e-9; f += xstep) {
    DrawLine(img, a.X(f), a.bottom, a.X(f), a.bottom + 4, kBlack);
    const std::string t = FormatTick(f);
    DrawText(img, a.X(f) - TextWidth(t, 1) / 2, a.bottom + 7, t, kBlack, 1);
  }
  int last_label_y = 1 << 30;
  for (size_t i = 0; i < kAccuracyThresholdsM.size(); ++i) {
    const double cm = 100 * kAccuracyThresholdsM[i];
    if (cm > a.ymax_cm) continue;
    DrawLine(img, a.left, a.Y(cm), a.right, a.Y(cm), kGrey, 3);
    if (last_label_y - a.Y(cm) < 10) continue;  // labels 10 px apart at least
    DrawText(img, a.right + 4, a.Y(cm) - 4, "A" + FormatTick(cm) + "cm", kGrey, 1);
    last_label_y = a.Y(cm);
  }
  DrawLine(img, a.left, a.top, a.left, a.bottom, kBlack);
  DrawLine(img, a.left, a.bottom, a.right, a.bottom, kBlack);
  DrawText(img, a.left, a.bottom + 18, "evaluated frame of the video", kBlack, 1);
  DrawText(img, 6, a.top - 14, "D_corr (cm); dashed: the A_d thresholds", kBlack, 1);
}

// One category: its axes, a line per video and the legend to the right.
void DrawCategoryPanel(RgbImage* img, int top, int height, const std::string& name,
                       const CategoryMetrics& c) {
  PlotArea a{60, top + 48, img->width - 250, top + height - 36, 1, 30};
  for (const auto& v : c.d_corr_per_video) {
    a.xmax = std::max(a.xmax, double(v.size()) - 1);
    for (double d : v)
      if (std::isfinite(d)) a.ymax_cm = std::max(a.ymax_cm, 100 * d);
  }
  a.ymax_cm = std::ceil(a.ymax_cm / 5) * 5;
  char title[160];
  std::snprintf(title, sizeof(title),
                "%s: %lld video%s, %lld frames, mean D_corr %.1f cm, A5cm %.2f", name.c_str(),
                static_cast<long long>(c.d_corr_per_video.size()),
                c.d_corr_per_video.size() == 1 ? "" : "s", static_cast<long long>(c.frames),
                100 * c.d_corr_m, c.accuracy[1]);
  DrawText(img, 10, top + 6, title, kBlack, 2);
  DrawAxes(img, a);
  const size_t shown = std::min<size_t>(c.d_corr_per_video.size(), 12);
  for (size_t vi = 0; vi < c.d_corr_per_video.size(); ++vi) {
    const auto& v = c.d_corr_per_video[vi];
    const Rgb& col = kPalette[vi % 8];
    for (size_t i = 1; i < v.size(); ++i) {
      if (!std::isfinite(v[i - 1]) || !std::isfinite(v[i])) continue;
      DrawLine(img, a.X(i - 1), a.Y(100 * v[i - 1]), a.X(i), a.Y(100 * v[i]), col);
    }
    if (vi >= shown) continue;
    const int ly = a.top + 12 * static_cast<int>(vi);
    FillRect(img, a.right + 36, ly + 2, a.right + 50, ly + 8, col);
    const std::string label = vi < c.video_names.size() ? c.video_names[vi] : "video";
    DrawText(img, a.right + 54, ly, label.substr(0, 30), kBlack, 1);
  }
  if (shown < c.d_corr_per_video.size()) {
    DrawText(img, a.right + 36, a.top + 12 * static_cast<int>(shown),
             "+ " + std::to_string(c.d_corr_per_video.size() - shown) + " more", kBlack, 1);
  }
}

}  // namespace

Status WriteDCorrPlot(const std::string& path, const ValidationReport& r, const ValidateOptions& o,
                      const std::string& init) {
  const int panel = 260, header = 40;
  RgbImage img(960, header + std::max<int>(1, static_cast<int>(r.categories.size())) * panel, 255);
  DrawText(&img, 10, 8,
           "D_corr over time: tracker " + o.tracker + ", init " + init + ", split " + o.split +
               ", " + r.task,
           kBlack, 2);
  int row = 0;
  for (const auto& [name, c] : r.categories)
    DrawCategoryPanel(&img, header + panel * row++, panel, name, c);
  return WritePngRgb(path, img.width, img.height, img.rgb);
}

}  // namespace vrg
