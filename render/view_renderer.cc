#include "render/view_renderer.h"

namespace vrg {
namespace {

class EmbreeViewRenderer : public ViewRenderer {
 public:
  explicit EmbreeViewRenderer(std::unique_ptr<EmbreeRenderer> r) : r_(std::move(r)) {}
  Status SetFrame(const std::vector<Vec3f>& garment_world,
                  const std::array<HandInput, 2>& hands) override {
    return r_->SetFrame(garment_world, hands);
  }
  Status RenderView(const Camera& camera, const std::vector<Light>& lights,
                    const Materials& materials, ViewImages* out) override {
    r_->Render(camera, lights, materials, out);
    return Status::Ok();
  }

 private:
  std::unique_ptr<EmbreeRenderer> r_;
};

}  // namespace

StatusOr<std::unique_ptr<ViewRenderer>> MakeEmbreeViewRenderer(const GarmentAsset& garment,
                                                               const ClothSimOptions& sim,
                                                               const RendererOptions& options) {
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<EmbreeRenderer> r,
                       EmbreeRenderer::Create(garment, sim, options));
  return std::unique_ptr<ViewRenderer>(new EmbreeViewRenderer(std::move(r)));
}

}  // namespace vrg
