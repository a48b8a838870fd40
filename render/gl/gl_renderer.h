// The OpenGL 3.3 renderer of the scene the Embree backend renders (render/embree_renderer.h): the
// garment (two-sided, front and back colours), the table box and the hands' joint spheres, with
// the same lights and materials, into the same ViewImages: sRGB colour, z-depth in metres (camera
// z written to a float target, not read back from the depth buffer), the instance mask and NOCS.
// The projection comes from the intrinsics with OpenCV's pixel centres, so a pixel means the same
// in both backends. Differences from Embree: no shadows, no garment texture, hands as 320-face
// spheres; rasterisation breaks ties on triangle edges differently from ray casting.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/hand_pose.h"
#include "core/status.h"
#include "render/camera.h"
#include "render/embree_renderer.h"
#include "render/gl/gl_context.h"
#include "render/render_config.h"
#include "render/view_renderer.h"

namespace vrg {

class GlRenderer {
 public:
  // Draws through `context` (made current here and before every call).
  static StatusOr<std::unique_ptr<GlRenderer>> Create(std::unique_ptr<GlContext> context,
                                                      const GarmentAsset& garment,
                                                      const ClothSimOptions& sim,
                                                      const RendererOptions& options);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  Status SetFrame(const std::vector<Vec3f>& garment_world, const std::array<HandInput, 2>& hands);
  Status Render(const Camera& camera, const std::vector<Light>& lights, const Materials& materials,
                ViewImages* out);
  std::string Describe() const;

  // For the viewer: wireframe polygons, and whether the hands are drawn (from the next Render).
  void SetDrawOptions(bool wireframe, bool hands);

 private:
  struct Impl;
  explicit GlRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The renderer behind the render job's interface, on `context`.
std::unique_ptr<ViewRenderer> AsViewRenderer(std::unique_ptr<GlRenderer> renderer);

// The clip-from-view matrix (column-major) of a pinhole camera for OpenGL, such that window pixel
// centres are OpenCV's: x_w = u + 0.5 and y_w = H - (v + 0.5).
std::array<float, 16> ClipFromView(const Camera& camera);

}  // namespace vrg
