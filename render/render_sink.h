// Where a render's frames go: a RenderSink per output format, behind one interface that
// RenderRecording drives (render_store.h). ZarrRenderSink writes the render store
// (schemas/RENDER_STORE.md); FilesRenderSink per-view image files (image_files.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/rigid3.h"
#include "recording/record_format.h"
#include "recording/recording_header.h"
#include "render/camera.h"
#include "render/embree_renderer.h"
#include "render/fusion.h"
#include "render/render_store_layout.h"
#include "zarr/zarr_store.h"

namespace vrg {

// What every frame of one recording's render shares.
struct RenderVideo {
  const RecordingHeader* header = nullptr;
  std::string group;              // the recording's group (its episode id)
  std::vector<int64_t> selected;  // recording frame index of each rendered frame
  std::vector<Camera> cameras;    // drawn per video
  uint64_t key = 0;               // VideoKey(episode id)
  RenderStoreDims dims;           // F, V, H, W, P, N, T
  FusionOptions fusion;           // with its seed mixed with `key`
  BloscCodec codec;               // of the compressed arrays of a new store group
  bool depth_noisy = false;       // the views carry a sensor's depth (depth_noise.h)
};

// Rendered frame k: the recording's frame and every view's images.
struct RenderedFrame {
  int64_t k = 0;
  const FrameRecord* frame = nullptr;
  const std::vector<ViewImages>* views = nullptr;
};

class RenderSink {
 public:
  virtual ~RenderSink() = default;
  // The group's attributes as an earlier render left them; null when there is none.
  virtual StatusOr<nlohmann::json> ExistingAttributes() const = 0;
  // An earlier render is resumed (same settings): take what it made as it is.
  virtual Status Resume() { return Status::Ok(); }
  // A new group with `attrs` and the video's constant data.
  virtual Status Create(const nlohmann::json& attrs) = 0;
  // Frame k is already written (by a killed or an earlier render).
  virtual bool FrameDone(int64_t k) const = 0;
  // Writes frame k, its completion mark last; `fusion_ns` gets the time spent fusing its point
  // cloud (0 when the format has none).
  virtual Status WriteFrame(const RenderedFrame& f, int64_t* fusion_ns) = 0;
  // Every frame is written: the attributes with `complete` true.
  virtual Status Finish(const nlohmann::json& attrs) = 0;
};

std::unique_ptr<RenderSink> MakeZarrRenderSink(const ZarrStore& store, const RenderVideo& video);
std::unique_ptr<RenderSink> MakeFilesRenderSink(const std::string& out_dir,
                                                const RenderVideo& video);

// Row-major 4x4 of a rigid transform.
std::array<float, 16> Matrix4(const Rigid3d& t);

}  // namespace vrg
