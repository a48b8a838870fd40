#include "validation/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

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

Status WriteDCorrPlot(const std::string& path, const ValidationReport& r) {
  const int W = 800, panel = 220, margin = 30;
  const int H = std::max<int>(1, static_cast<int>(r.categories.size())) * panel;
  std::vector<uint8_t> img(static_cast<size_t>(W) * H * 3, 255);
  auto put = [&](int x, int y, const uint8_t* c) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    uint8_t* p = &img[3 * (static_cast<size_t>(y) * W + x)];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  };
  auto line = [&](int x0, int y0, int x1, int y1, const uint8_t* c) {
    const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0)) + 1;
    for (int i = 0; i <= n; ++i) put(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, c);
  };
  static const uint8_t kPalette[6][3] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                                         {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};
  const uint8_t grey[3] = {170, 170, 170}, black[3] = {0, 0, 0};
  int row = 0;
  for (const auto& [name, c] : r.categories) {
    const int top = row * panel + 10, bottom = (row + 1) * panel - margin;
    double ymax = 0.30;  // m; at least 30 cm
    size_t xmax = 1;
    for (const auto& v : c.d_corr_per_video) {
      xmax = std::max(xmax, v.size());
      for (double d : v) {
        if (std::isfinite(d)) ymax = std::max(ymax, d);
      }
    }
    line(margin, top, margin, bottom, black);
    line(margin, bottom, W - 10, bottom, black);
    for (double cm : {0.03, 0.05, 0.10, 0.15}) {  // the A_d thresholds
      const int y = bottom - static_cast<int>((bottom - top) * cm / ymax);
      for (int x = margin; x < W - 10; x += 4) put(x, y, grey);
    }
    for (size_t vi = 0; vi < c.d_corr_per_video.size(); ++vi) {
      const auto& v = c.d_corr_per_video[vi];
      const uint8_t* col = kPalette[vi % 6];
      for (size_t i = 1; i < v.size(); ++i) {
        if (!std::isfinite(v[i - 1]) || !std::isfinite(v[i])) continue;
        auto px = [&](size_t k) {
          return margin + static_cast<int>((W - 10 - margin) * k / std::max<size_t>(1, xmax - 1));
        };
        auto py = [&](double d) { return bottom - static_cast<int>((bottom - top) * d / ymax); };
        line(px(i - 1), py(v[i - 1]), px(i), py(v[i]), col);
      }
    }
    ++row;
  }
  return WritePngRgb(path, W, H, img);
}

}  // namespace vrg
