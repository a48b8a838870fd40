#include "apps/view_overlay.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>

#include "image/draw.h"

namespace vrg {
namespace {

// Pixel of a world point seen by `c`; false nearer than its near plane or far outside the image
// (a line to it would be thousands of pixels long).
bool Project(const Camera& c, const Vec3d& world, double* u, double* v) {
  const Vec3d p = c.Project(world);
  if (!(p.z >= c.near_m)) return false;
  *u = p.x, *v = p.y;
  const double margin = 2.0 * std::max(c.width, c.height);
  return *u > -margin && *u<c.width + margin&& * v> - margin && *v < c.height + margin;
}

void DrawGrasps(const Camera& c, const FrameRecord& f, RgbImage* img) {
  const Rgb colours[2] = {{60, 110, 255}, {255, 60, 60}};
  for (int h = 0; h < 2; ++h) {
    for (int32_t id : f.grip_vertex_ids[h]) {
      if (id < 0 || id >= static_cast<int32_t>(f.positions.size())) continue;
      double u = 0, v = 0;
      if (!Project(c, ToDouble(f.positions[id]), &u, &v)) continue;
      const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
      FillRect(img, x - 3, y - 3, x + 4, y + 4, colours[h]);
    }
  }
}

// Each other camera as its centre and the rays through its image corners, 0.25 m long.
void DrawFrusta(const Camera& c, const std::vector<Camera>& rig, RgbImage* img) {
  const Rgb yellow{250, 210, 40};
  for (const Camera& other : rig) {
    if (other.name == c.name && Norm(other.CenterInWorld() - c.CenterInWorld()) < 1e-9) continue;
    const Vec3d o = other.CenterInWorld();
    const double corners[4][2] = {{0, 0},
                                  {double(other.width), 0},
                                  {double(other.width), double(other.height)},
                                  {0, double(other.height)}};
    double pu[4], pv[4], ou = 0, ov = 0;
    bool ok = Project(c, o, &ou, &ov);
    for (int k = 0; k < 4 && ok; ++k) {
      ok = Project(c, o + other.RayDirection(corners[k][0], corners[k][1]) * 0.25, &pu[k], &pv[k]);
    }
    if (!ok) continue;
    for (int k = 0; k < 4; ++k) {
      DrawLine(img, int(ou), int(ov), int(pu[k]), int(pv[k]), yellow);
      DrawLine(img, int(pu[k]), int(pv[k]), int(pu[(k + 1) % 4]), int(pv[(k + 1) % 4]), yellow);
    }
    DrawText(img, int(ou) + 4, int(ov) + 4, other.name, yellow, 1);
  }
}

void DrawScrubBar(const ScrubBar& bar, RgbImage* img) {
  if (bar.frames < 2) return;
  const auto [x0, y0, x1, y1] = ScrubBarRect(img->width, img->height);
  const int at = ScrubColumn(bar.frame, bar.frames, img->width);
  FillRect(img, x0, y0, x1, y1, {70, 70, 70});
  FillRect(img, x0, y0, at, y1, {200, 200, 200});
  for (int64_t f : bar.phase_starts) {
    const int x = ScrubColumn(f, bar.frames, img->width);
    FillRect(img, x, y0 - 5, x + 2, y0, {250, 210, 40});
  }
  FillRect(img, at - 1, y0 - 2, at + 2, y1 + 2, {255, 255, 255});
}

}  // namespace

std::array<int, 4> ScrubBarRect(int width, int height) {
  constexpr int kMargin = 8, kHeight = 10;
  return {kMargin, height - kMargin - kHeight, std::max(kMargin + 2, width - kMargin),
          height - kMargin};
}

int ScrubColumn(int64_t frame, int64_t frames, int width) {
  const auto r = ScrubBarRect(width, 0);
  if (frames < 2) return r[0];
  const double t = std::clamp(double(frame) / double(frames - 1), 0.0, 1.0);
  return r[0] + static_cast<int>(std::lround(t * (r[2] - r[0] - 1)));
}

int64_t ScrubFrameAt(double x, int64_t frames, int width) {
  const auto r = ScrubBarRect(width, 0);
  if (frames < 2) return 0;
  const double t = std::clamp((x - r[0]) / double(r[2] - r[0] - 1), 0.0, 1.0);
  return static_cast<int64_t>(std::lround(t * double(frames - 1)));
}

std::array<int, 4> Letterbox(int image_width, int image_height, int fb_width, int fb_height) {
  const double s = std::min(double(fb_width) / image_width, double(fb_height) / image_height);
  const int w = int(image_width * s), h = int(image_height * s);
  return {(fb_width - w) / 2, (fb_height - h) / 2, w, h};
}

bool WindowToImage(double x, double y, int win_w, int win_h, int fb_w, int fb_h, int image_width,
                   int image_height, double* u, double* v) {
  if (win_w <= 0 || win_h <= 0) return false;
  const auto [lx, ly, w, h] = Letterbox(image_width, image_height, fb_w, fb_h);
  // Framebuffer pixels from the top (the letterbox is symmetric, so ly is also the top margin).
  const double fx = x * fb_w / win_w, fy = y * fb_h / win_h;
  *u = (fx - lx) * image_width / std::max(w, 1);
  *v = (fy - ly) * image_height / std::max(h, 1);
  return *u >= 0 && *v >= 0 && *u < image_width && *v < image_height;
}

RgbImage ComposeView(const ViewImages& view, const Camera& camera, const FrameRecord& frame,
                     const std::vector<Camera>& rig, const Overlay& overlay) {
  RgbImage img(view.width, view.height, 0);
  const size_t n = static_cast<size_t>(view.width) * view.height;
  for (size_t i = 0; i < n; ++i) {
    if (!overlay.nocs) {
      for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = view.rgb[3 * i + c];
      continue;
    }
    const Vec3f q = view.Nocs(i);
    const float ch[3] = {q.x, q.y, q.z};
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * i + c] =
          std::isfinite(ch[c]) ? uint8_t(std::lround(std::clamp(ch[c], 0.f, 1.f) * 255)) : 0;
  }
  if (overlay.grasps) DrawGrasps(camera, frame, &img);
  if (overlay.frusta) DrawFrusta(camera, rig, &img);
  for (size_t l = 0; l < overlay.hud.size(); ++l) {
    const int y = 6 + static_cast<int>(l) * TextLineHeight(1);
    DrawText(&img, 7, y + 1, overlay.hud[l], {0, 0, 0}, 1);  // a shadow, for light backgrounds
    DrawText(&img, 6, y, overlay.hud[l], {255, 255, 255}, 1);
  }
  DrawScrubBar(overlay.scrub, &img);
  return img;
}

void ShowImage(const RgbImage& image, int window_width, int window_height) {
  static GLuint texture = 0, fbo = 0;
  if (!texture) {
    glGenTextures(1, &texture);
    glGenFramebuffers(1, &fbo);
  }
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
               image.rgb.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(0, 0, window_width, window_height);
  glClearColor(0.1f, 0.1f, 0.1f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  const auto [x, y, w, h] = Letterbox(image.width, image.height, window_width, window_height);
  // The image's row 0 is its top: blit it upside down into GL's bottom-up window.
  glBlitFramebuffer(0, 0, image.width, image.height, x, y + h, x + w, y, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace vrg
