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

}  // namespace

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
  const double s =
      std::min(double(window_width) / image.width, double(window_height) / image.height);
  const int w = int(image.width * s), h = int(image.height * s);
  const int x = (window_width - w) / 2, y = (window_height - h) / 2;
  // The image's row 0 is its top: blit it upside down into GL's bottom-up window.
  glBlitFramebuffer(0, 0, image.width, image.height, x, y + h, x + w, y, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace vrg
