// The offscreen OSMesa context (Mesa's llvmpipe; no display needed) and the GL backend on it for
// the render job. Executables that link this library get OSMesa's GL.
#pragma once

#include <memory>
#include <string>

#include "render/gl/gl_context.h"
#include "render/gl/gl_renderer.h"
#include "render/view_renderer.h"

namespace vrg {

// An offscreen context (the renderer draws into its own framebuffers).
StatusOr<std::unique_ptr<GlContext>> CreateOsMesaContext();

// The GL backend behind the render job's interface, on a new OSMesa context each.
StatusOr<std::unique_ptr<ViewRenderer>> MakeGlViewRenderer(const GarmentAsset& garment,
                                                           const ClothSimOptions& sim,
                                                           const RendererOptions& options);

// "OSMesa: <GL version>, <renderer>", or why no context could be made.
std::string DescribeOsMesaGl();

}  // namespace vrg
