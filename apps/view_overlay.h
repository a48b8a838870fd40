// What the viewer shows: the rendered view (colour or NOCS) with its overlays drawn on the CPU
// (the grasped vertices, the other rig cameras' frusta, a heads-up text), then put on screen.
#pragma once

#include <string>
#include <vector>

#include "image/text.h"
#include "recording/record_format.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

struct Overlay {
  bool nocs = false;             // NOCS as colours instead of the shaded view
  bool grasps = true;            // the grasped vertices: left hand blue, right red
  bool frusta = true;            // the rig cameras other than the one looked through
  std::vector<std::string> hud;  // lines of text, top left
};

RgbImage ComposeView(const ViewImages& view, const Camera& camera, const FrameRecord& frame,
                     const std::vector<Camera>& rig, const Overlay& overlay);

// Draws `image` into the current context's window (letterboxed, rows top to bottom).
void ShowImage(const RgbImage& image, int window_width, int window_height);

}  // namespace vrg
