// The render preview: one labelled contact sheet of a representative frame, every view's RGB,
// depth, mask and NOCS side by side, with the episode, the frame, its time and the task phase in
// the heading and a legend per channel.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "recording/recording_reader.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

// Which frame to show.
struct PreviewPick {
  int64_t k = 0;      // index among the selected (rendered) frames
  int64_t frame = 0;  // the recording's frame index
  double time_s = 0;  // since the recording's start
  std::string phase;  // the task phase it falls in ("" when the recording has none)
};

// `requested` >= 0 picks the k-th selected frame (clamped); -1 the most representative one: the
// selected frame where the garment covers most of the table seen from above (3 cm cells holding a
// vertex; the earliest of equals), so that the sheet shows it open rather than hanging edge-on.
StatusOr<PreviewPick> ChoosePreviewFrame(const RecordingReader& reader,
                                         const std::vector<int64_t>& selected, int64_t requested);

// Rows: views (named by their cameras); columns: RGB, depth (near white, far dark, its range in
// the legend), mask (legend of the labels) and NOCS as RGB; half resolution.
Status WritePreviewSheet(const std::string& path, const std::vector<ViewImages>& views,
                         const std::vector<Camera>& cameras, const std::string& episode_id,
                         const PreviewPick& pick, int64_t frames);

}  // namespace vrg
