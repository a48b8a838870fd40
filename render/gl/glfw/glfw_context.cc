#include "render/gl/glfw/glfw_context.h"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>

#include <cstdlib>

namespace vrg {
namespace {

std::string& LastGlfwError() {
  static std::string error;
  return error;
}

}  // namespace

GlfwWindow::~GlfwWindow() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

Status GlfwWindow::MakeCurrent() {
  glfwMakeContextCurrent(window_);
  return Status::Ok();
}

std::string GlfwWindow::Describe() const {
  auto str = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return std::string("GLFW ") + glfwGetVersionString() + ": " + str(GL_VERSION) + ", " +
         str(GL_RENDERER);
}

bool GlfwWindow::ShouldClose() const { return glfwWindowShouldClose(window_); }

void GlfwWindow::SwapAndPoll() {
  glfwSwapBuffers(window_);
  glfwPollEvents();
}

void GlfwWindow::SetTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

void GlfwWindow::FramebufferSize(int* width, int* height) const {
  glfwGetFramebufferSize(window_, width, height);
}

StatusOr<std::unique_ptr<GlfwWindow>> CreateGlfwWindow(int width, int height,
                                                       const std::string& title, bool visible) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    return Status::InvalidArgument(
        "no display: DISPLAY is not set, so no window can open (run under X or `xvfb-run`, or "
        "render offscreen with `vrgarment render --backend gl`)");
  }
  glfwSetErrorCallback([](int, const char* what) { LastGlfwError() = what; });
  if (!glfwInit()) {
    return Status::Internal("GLFW cannot start on DISPLAY=" + std::string(display) + ": " +
                            LastGlfwError() +
                            " (or render offscreen: `vrgarment render "
                            "--backend gl`)");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w) {
    glfwTerminate();
    return Status::Internal("GLFW: no OpenGL 3.3 core window on DISPLAY=" + std::string(display) +
                            ": " + LastGlfwError());
  }
  glfwMakeContextCurrent(w);
  glfwSwapInterval(1);
  return std::unique_ptr<GlfwWindow>(new GlfwWindow(w));
}

}  // namespace vrg
