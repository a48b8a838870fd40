#include "render/gl/osmesa/osmesa_context.h"

#include <GL/osmesa.h>

#include <vector>

namespace vrg {
namespace {

class OsMesaContext : public GlContext {
 public:
  explicit OsMesaContext(OSMesaContext ctx) : ctx_(ctx), buffer_(4, 0) {}
  ~OsMesaContext() override { OSMesaDestroyContext(ctx_); }

  Status MakeCurrent() override {
    // A 1x1 default buffer: the renderer draws into framebuffer objects.
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
      return Status::Internal("OSMesa: OSMesaMakeCurrent failed");
    return Status::Ok();
  }

  std::string Describe() const override {
    auto str = [](GLenum name) {
      const GLubyte* s = glGetString(name);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return "OSMesa: " + str(GL_VERSION) + ", " + str(GL_RENDERER);
  }

 private:
  OSMesaContext ctx_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

StatusOr<std::unique_ptr<GlContext>> CreateOsMesaContext() {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) return Status::Internal("OSMesa: cannot create an OpenGL 3.3 core context");
  auto out = std::make_unique<OsMesaContext>(ctx);
  VRG_RETURN_IF_ERROR(out->MakeCurrent());
  return std::unique_ptr<GlContext>(std::move(out));
}

StatusOr<std::unique_ptr<ViewRenderer>> MakeGlViewRenderer(const GarmentAsset& garment,
                                                           const ClothSimOptions& sim,
                                                           const RendererOptions& options) {
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<GlContext> context, CreateOsMesaContext());
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<GlRenderer> r,
                       GlRenderer::Create(std::move(context), garment, sim, options));
  return AsViewRenderer(std::move(r));
}

std::string DescribeOsMesaGl() {
  StatusOr<std::unique_ptr<GlContext>> c = CreateOsMesaContext();
  return c.ok() ? (*c)->Describe() : c.status().message();
}

}  // namespace vrg
