// Re-rendering a recording into a render store (zarr v2, docs/RENDERING.md): frames selected at
// `fps` from the recording, each rendered from every camera of the rig (drawn per video) under
// the lights, fused into a labelled point cloud, and written frame by frame (one chunk per frame
// and array; memory stays flat in the number of frames). The GT mesh, grasped vertex ids and hand
// poses are copied from the recording. A killed render resumes: frames whose `frame_index` chunk
// (written last) exists are skipped, provided the store was made with the same settings.
// With RenderFormat::kFiles the same frames go to per-view image files instead (image_files.h);
// a frame is done when its meta.json (written last) exists; settings live in render.json.
// With RenderFormat::kFiles the same frames go to per-view image files instead (image_files.h);
// a frame is done when its meta.json (written last) exists; settings live in render.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/progress.h"
#include "render/depth_noise.h"
#include "render/embree_renderer.h"
#include "render/fusion.h"
#include "render/render_config.h"
#include "render/view_renderer.h"
#include "zarr/zarr_store.h"

namespace vrg {

enum class RenderFormat {
  kZarr,   // the render store (above)
  kFiles,  // OUT/<episode>/<frame 6d>/<view>/{rgb.png, mask.png, depth.exr,
           // depth_mm.png, nocs.exr} + meta.json
};

struct RenderJobOptions {
  RenderFormat format = RenderFormat::kZarr;
  // Frames rendered per second of recording (the paper re-renders at 10); (0, 240].
  double fps = 10;
  FusionOptions fusion;
  RendererOptions renderer;
  std::string preview_png;     // labelled contact sheet (render_preview.h); empty = none
  int64_t preview_frame = -1;  // the selected frame it shows; -1 = the most spread out
  // The compressed arrays' blosc codec in a new group (a resumed group keeps its own); lz4 level 1
  // by default, the fastest to write and read (bench/storage_bench, docs/BENCHMARKS.md).
  BloscCodec codec;
  // Which renderer draws the views: "embree" (renderer_factory empty) or another backend's name
  // with its factory (render/gl/: "gl"). Stored in the settings; a resumed group keeps its own.
  std::string backend = "embree";
  ViewRendererFactory renderer_factory;
  // A depth sensor's noise on a copy of the depth, from which the cloud is fused (depth_noise.h);
  // its seed, with the video, frame and view, draws it.
  DepthNoiseOptions depth_noise;
  Status Check() const;
};

struct RenderReport {
  std::string episode_id, group;
  int64_t frames = 0;  // selected frames
  int64_t frames_rendered = 0;
  int64_t frames_skipped = 0;  // already in the store
  double wall_s = 0;
  double render_ms_per_frame = 0;  // tracing + shading, all views
  // Fusion runs beside the image chunks' compression: its own wall time (longer than alone, as
  // it shares the cores), and the rest of that stage; the three sum to the frame's time.
  double fusion_ms_per_frame = 0;
  double write_ms_per_frame = 0;  // encoding + zarr writes
  // The source: its frames, and whether it was closed cleanly (else the frames a scan found).
  int64_t recording_frames = 0;
  bool recording_complete = true;
  uint64_t recording_damaged_bytes = 0;
  uint64_t bytes = 0;  // the group on disk
  double bytes_per_frame() const { return frames > 0 ? double(bytes) / double(frames) : 0; }
  // group, frames (selected, rendered, skipped), the timings, the source's state and the bytes;
  // not episode_id.
  nlohmann::json ToJson() const;
};

// The memory a render of `rig` needs (bytes), estimated from its largest views: per pixel the
// image rows (RGB, depth, mask, NOCS as float and half), the staged chunks and the hit buffers
// (~48 bytes), per cloud point ~40 bytes, plus 256 MiB for the scene and the process.
int64_t EstimateRenderBytes(const RigConfig& rig, const RenderJobOptions& options);
// OK when the estimate fits in the memory the process may use: the smaller of its address-space
// limit (ulimit -v) and the machine's available memory; else an error saying what is needed.
Status CheckRenderMemory(const RigConfig& rig, const RenderJobOptions& options);

// Frame indices of a recording of `frames` frames at `rate_hz` selected at `fps`: the first frame
// at or after each 1/fps slot.
std::vector<int64_t> SelectFrames(const std::vector<int64_t>& frame_times_ns, double fps);

// 64-bit key of a video for seeding (FNV-1a of the episode id).
uint64_t VideoKey(const std::string& episode_id);

StatusOr<RenderReport> RenderRecording(const std::string& recording_path, const RigConfig& rig,
                                       const LightsConfig& lights, const RenderJobOptions& options,
                                       const ZarrStore& store, ProgressReporter* progress);

}  // namespace vrg
