// A GLFW window with an OpenGL 3.3 core context, for the viewer: the GL renderer draws into it
// like into an OSMesa context, and the window shows the result. Needs an X display (DISPLAY);
// without one the error says so and points to the offscreen backend.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "render/gl/gl_context.h"

struct GLFWwindow;

namespace vrg {

class GlfwWindow : public GlContext {
 public:
  ~GlfwWindow() override;
  Status MakeCurrent() override;
  std::string Describe() const override;

  GLFWwindow* window() const { return window_; }
  bool ShouldClose() const;
  void SwapAndPoll();  // shows the drawn frame, handles events
  void SetTitle(const std::string& title);
  // The drawable's size in pixels.
  void FramebufferSize(int* width, int* height) const;

 private:
  friend StatusOr<std::unique_ptr<GlfwWindow>> CreateGlfwWindow(int, int, const std::string&, bool);
  explicit GlfwWindow(GLFWwindow* w) : window_(w) {}
  GLFWwindow* window_;
};

// `visible` false: a hidden window (scripted screenshots).
StatusOr<std::unique_ptr<GlfwWindow>> CreateGlfwWindow(int width, int height,
                                                       const std::string& title, bool visible);

}  // namespace vrg
