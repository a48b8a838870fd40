// What the viewer shows: the rendered view (colour or NOCS) with its overlays drawn on the CPU
// (the grasped vertices, the other rig cameras' frusta, a heads-up text), then put on screen.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "image/text.h"
#include "recording/record_format.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

// The bar along the bottom: how far playback is, where each phase starts; clicking or dragging on
// it seeks.
struct ScrubBar {
  int64_t frame = 0, frames = 0;      // the frame shown, of how many (no bar below 2)
  std::vector<int64_t> phase_starts;  // frames where a phase begins (yellow ticks)
};

struct Overlay {
  bool nocs = false;             // NOCS as colours instead of the shaded view
  bool grasps = true;            // the grasped vertices: left hand blue, right red
  bool frusta = true;            // the rig cameras other than the one looked through
  std::vector<std::string> hud;  // lines of text, top left
  ScrubBar scrub;
};

RgbImage ComposeView(const ViewImages& view, const Camera& camera, const FrameRecord& frame,
                     const std::vector<Camera>& rig, const Overlay& overlay);

// The scrub bar's rectangle in an image of this size: x0, y0, x1, y1 (pixels, ends exclusive).
std::array<int, 4> ScrubBarRect(int width, int height);
// The bar's column for a frame, and the frame (clamped) nearest a column.
int ScrubColumn(int64_t frame, int64_t frames, int width);
int64_t ScrubFrameAt(double x, int64_t frames, int width);

// Where ShowImage puts an image in a framebuffer: x, y (from the bottom), width, height (pixels).
std::array<int, 4> Letterbox(int image_width, int image_height, int fb_width, int fb_height);
// The image pixel under a cursor at (x, y) window coordinates (a window of win_w x win_h, its
// framebuffer fb_w x fb_h); false off the image.
bool WindowToImage(double x, double y, int win_w, int win_h, int fb_w, int fb_h, int image_width,
                   int image_height, double* u, double* v);

// Draws `image` into the current context's window (letterboxed, rows top to bottom).
void ShowImage(const RgbImage& image, int window_width, int window_height);

}  // namespace vrg
