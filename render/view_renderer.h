// One interface over the renderers of a frame's views (the Embree backend, and the OpenGL one in
// render/gl/), so that the render job draws with either: the garment and hands moved once per
// frame, then each view into ViewImages.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "render/embree_renderer.h"

namespace vrg {

class ViewRenderer {
 public:
  virtual ~ViewRenderer() = default;
  virtual Status SetFrame(const std::vector<Vec3f>& garment_world,
                          const std::array<HandInput, 2>& hands) = 0;
  virtual Status RenderView(const Camera& camera, const std::vector<Light>& lights,
                            const Materials& materials, ViewImages* out) = 0;
};

// Makes a renderer of a recording's garment and table.
using ViewRendererFactory = std::function<StatusOr<std::unique_ptr<ViewRenderer>>(
    const GarmentAsset& garment, const ClothSimOptions& sim, const RendererOptions& options)>;

// The Embree backend behind the interface.
StatusOr<std::unique_ptr<ViewRenderer>> MakeEmbreeViewRenderer(const GarmentAsset& garment,
                                                               const ClothSimOptions& sim,
                                                               const RendererOptions& options);

}  // namespace vrg
