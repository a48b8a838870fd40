// The render benchmark (`vrgarment bench render`, bench/render_bench): a 2,000-vertex Tshirt lying
// crumpled on the table with both hands over it, 4 views of 640x480 from the vrfolding ring, for
// `frames` frames through the whole pipeline (refit, RGB + depth + mask + NOCS, fusion to 30,000
// points, zarr write to a temporary store); in the same run the trace-only ceiling (refit + primary
// rays, no shading, no labels, no I/O), timed once before and once after the full pipeline and
// averaged. Reports frames/s of both and their ratio.
#pragma once

#include <nlohmann/json.hpp>

#include "core/status.h"
#include "render/view_renderer.h"

namespace vrg {

struct RenderBenchmarkResult {
  int width = 0, height = 0, views = 0, threads = 0, frames = 0;
  double fps = 0;                                     // full pipeline
  double ceiling_fps = 0;                             // trace only
  double ratio = 0;                                   // fps / ceiling_fps
  double render_ms = 0, fusion_ms = 0, write_ms = 0;  // per frame, full pipeline
  // With a second backend: its full pipeline on the same frames, in the same run, and its
  // frames/s over Embree's (0 when not run).
  std::string backend;
  double backend_fps = 0, backend_ratio = 0, backend_render_ms = 0;
  nlohmann::json ToJson() const;  // every field by its name
};

// `threads` = 0: all cores. `backend` (with its factory) is run too, after Embree's pipeline.
StatusOr<RenderBenchmarkResult> RunRenderBenchmark(int frames = 40, int threads = 0,
                                                   const std::string& backend = "",
                                                   const ViewRendererFactory& factory = nullptr);

}  // namespace vrg
