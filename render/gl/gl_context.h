// An OpenGL 3.3 core context behind one small interface, so that the renderer does not know
// whether it draws offscreen (osmesa/: software llvmpipe, no display) or into a window (glfw/).
// The renderer's library calls GL without linking it: each executable links exactly one GL
// implementation (OSMesa's, or libGL with GLFW), never both.
#pragma once

#include <memory>
#include <string>

#include "core/status.h"

namespace vrg {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on the calling thread.
  virtual Status MakeCurrent() = 0;
  // "OSMesa: 4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual std::string Describe() const = 0;
};

}  // namespace vrg
