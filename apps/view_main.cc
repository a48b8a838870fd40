// `vrgarment-view` (run as `vrgarment view`): a GLFW window that plays a recording, or a render
// store's group, through the GL renderer (view_source.h). Its own executable: it draws with libGL,
// which must not meet the OSMesa of `vrgarment` in one process.
//
// Keys: space play/pause, right/left step, up/down speed x2 / /2, home/end first/last frame,
// [ and ] jump 10 %, 0 free camera, 1-9 a rig camera, N NOCS colours, W wireframe, H hands,
// G grasped vertices, F the other rig cameras' frusta, I (a store) its images as stored through
// the rig camera, P screenshot (the render without overlays), Q or Esc quit. Mouse: a click or drag
// on the bar at the bottom scrubs (it marks where each phase starts); elsewhere (free camera) left
// drag orbits, right drag pans, the wheel zooms. The heads-up text and the title show the frame,
// time, phase, grasps and speed.
#include <CLI/CLI.hpp>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/view_overlay.h"
#include "apps/view_source.h"
#include "image/png.h"
#include "render/gl/gl_renderer.h"
#include "render/gl/glfw/glfw_context.h"

namespace vrg {
namespace {

struct ViewArgs {
  std::string source, rig = "vrfolding", lights = "default", out;
  int64_t screenshot_at = -1;
  int camera = -1;  // -1: the free camera
  int width = 960, height = 720;
  int64_t loop_frames = -1;    // stop the interactive loop after this many drawn frames (tests)
  bool with_overlays = false;  // --screenshot-at: what the window shows, overlays included
  bool stored = false;         // a store's images through a rig camera, not re-rendered
  std::vector<double> orbit;   // the free camera's yaw and pitch (degrees) and distance (m)
};

// The orbiting camera: yaw and pitch (rad) about a target, at a distance (m).
struct Orbit {
  Vec3d target;
  double yaw = 0.6, pitch = 0.7, distance = 1.8;
  Camera ToCamera(int w, int h) const {
    Camera c;
    c.name = "free";
    c.width = w, c.height = h;
    c.fx = c.fy = 0.5 * h / std::tan(0.5 * 50 * M_PI / 180);
    c.cx = 0.5 * w - 0.5, c.cy = 0.5 * h - 0.5;
    const Vec3d eye =
        target + Vec3d(distance * std::cos(pitch) * std::sin(yaw), distance * std::sin(pitch),
                       distance * std::cos(pitch) * std::cos(yaw));
    c.cam_from_world = LookAt(eye, target, {0, 1, 0});
    return c;
  }
};

struct Viewer {
  std::unique_ptr<ViewSource> source;
  std::unique_ptr<GlRenderer> renderer;
  GlfwWindow* window = nullptr;
  Orbit orbit;
  int camera = -1;
  int64_t frame = 0;
  double speed = 1, clock_s = 0;
  bool playing = true, wireframe = false, hands = true, screenshot = false;
  bool stored = false;  // through a rig camera of a store: its images as stored
  Overlay overlay;
  FrameRecord current;  // the frame drawn last, and through which camera
  Camera current_camera;
  double mouse_x = 0, mouse_y = 0;
  int button = -1;
  bool scrubbing = false;  // the left button went down on the scrub bar
  ViewImages images;
};

Viewer* ViewerOf(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

void OnKey(GLFWwindow* w, int key, int, int action, int) {
  if (action == GLFW_RELEASE) return;
  Viewer& v = *ViewerOf(w);
  const int64_t last = v.source->frames() - 1;
  const double rate = v.source->frame_rate_hz();
  auto go = [&](int64_t f) {
    v.frame = std::clamp<int64_t>(f, 0, last);
    v.clock_s = v.frame / rate;
  };
  switch (key) {
    case GLFW_KEY_SPACE:
      v.playing = !v.playing;
      break;
    case GLFW_KEY_RIGHT:
      v.playing = false, go(v.frame + 1);
      break;
    case GLFW_KEY_LEFT:
      v.playing = false, go(v.frame - 1);
      break;
    case GLFW_KEY_UP:
      v.speed = std::min(v.speed * 2, 16.0);
      break;
    case GLFW_KEY_DOWN:
      v.speed = std::max(v.speed / 2, 1.0 / 16);
      break;
    case GLFW_KEY_HOME:
      go(0);
      break;
    case GLFW_KEY_END:
      go(last);
      break;
    case GLFW_KEY_LEFT_BRACKET:
      go(v.frame - (last + 1) / 10);
      break;
    case GLFW_KEY_RIGHT_BRACKET:
      go(v.frame + (last + 1) / 10);
      break;
    case GLFW_KEY_G:
      v.overlay.grasps = !v.overlay.grasps;
      break;
    case GLFW_KEY_F:
      v.overlay.frusta = !v.overlay.frusta;
      break;
    case GLFW_KEY_N:
      v.overlay.nocs = !v.overlay.nocs;
      break;
    case GLFW_KEY_W:
      v.wireframe = !v.wireframe;
      break;
    case GLFW_KEY_H:
      v.hands = !v.hands;
      break;
    case GLFW_KEY_I:
      v.stored = !v.stored && v.source->has_images();
      break;
    case GLFW_KEY_P:
      v.screenshot = true;
      break;
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
      glfwSetWindowShouldClose(w, GLFW_TRUE);
      break;
    default:
      if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) {
        const int k = key - GLFW_KEY_1;
        v.camera = key == GLFW_KEY_0 || k >= static_cast<int>(v.source->cameras().size()) ? -1 : k;
      }
  }
}

// Whether the cursor at (x, y) is over the scrub bar; if so seeks to its column's frame.
bool ScrubTo(GLFWwindow* w, Viewer& v, double x, double y, bool anywhere_along) {
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  const int iw = v.images.width, ih = v.images.height;
  double u = 0, px = 0;
  const bool on_image = WindowToImage(x, y, ww, wh, fw, fh, iw, ih, &u, &px);
  const auto [x0, y0, x1, y1] = ScrubBarRect(iw, ih);
  if (!anywhere_along && !(on_image && px >= y0 - 4 && px < y1 + 4 && u >= x0 - 4 && u < x1 + 4))
    return false;
  const int64_t frames = v.source->frames();
  v.frame = ScrubFrameAt(u, frames, iw);
  v.clock_s = v.frame / v.source->frame_rate_hz();
  v.playing = false;
  return true;
}

void OnCursor(GLFWwindow* w, double x, double y) {
  Viewer& v = *ViewerOf(w);
  const double dx = x - v.mouse_x, dy = y - v.mouse_y;
  v.mouse_x = x, v.mouse_y = y;
  if (v.scrubbing) {
    ScrubTo(w, v, x, y, /*anywhere_along=*/true);
  } else if (v.button == GLFW_MOUSE_BUTTON_LEFT) {
    v.orbit.yaw -= 0.01 * dx;
    v.orbit.pitch = std::clamp(v.orbit.pitch + 0.01 * dy, -1.5, 1.5);
  } else if (v.button == GLFW_MOUSE_BUTTON_RIGHT) {
    const double s = 0.0015 * v.orbit.distance;
    v.orbit.target.x -= s * (dx * std::cos(v.orbit.yaw));
    v.orbit.target.z += s * (dx * std::sin(v.orbit.yaw));
    v.orbit.target.y += s * dy;
  }
}

void OnButton(GLFWwindow* w, int button, int action, int) {
  Viewer& v = *ViewerOf(w);
  v.button = action == GLFW_PRESS ? button : -1;
  v.scrubbing = false;
  if (action == GLFW_PRESS && button == GLFW_MOUSE_BUTTON_LEFT) {
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    v.mouse_x = x, v.mouse_y = y;
    v.scrubbing = ScrubTo(w, v, x, y, /*anywhere_along=*/false);
  }
}

void OnScroll(GLFWwindow* w, double, double dy) {
  Orbit& o = ViewerOf(w)->orbit;
  o.distance = std::clamp(o.distance * std::pow(0.9, dy), 0.2, 10.0);
}

// Renders the current frame through the chosen camera into v.images (and the window's targets),
// or reads a store's images of it.
Status DrawFrame(Viewer& v, int width, int height) {
  ViewSource& src = *v.source;
  VRG_ASSIGN_OR_RETURN(v.current, src.ReadFrame(v.frame));
  const FrameRecord& f = v.current;
  v.current_camera = v.camera >= 0 ? src.cameras()[v.camera] : v.orbit.ToCamera(width, height);
  const Camera& cam = v.current_camera;
  const bool stored = v.stored && v.camera >= 0 && src.has_images();
  if (stored) {
    VRG_RETURN_IF_ERROR(src.ReadImages(v.frame, v.camera, &v.images));
  } else {
    v.renderer->SetDrawOptions(v.wireframe, v.hands);
    VRG_RETURN_IF_ERROR(v.renderer->SetFrame(f.positions, f.hands));
    VRG_RETURN_IF_ERROR(v.renderer->Render(cam, src.lights(), src.materials(), &v.images));
  }
  char title[256];
  int grasps = (f.grip_vertex_ids[0][0] >= 0) + (f.grip_vertex_ids[1][0] >= 0);
  const std::vector<std::string>& phase = src.phase_at();
  std::snprintf(title, sizeof(title), "%s  frame %lld/%lld  %.2f s  %s  %d grasp(s)  %s%s x%.3g%s",
                src.name().c_str(), static_cast<long long>(v.frame),
                static_cast<long long>(src.frames() - 1), v.frame / src.frame_rate_hz(),
                v.frame < static_cast<int64_t>(phase.size()) ? phase[v.frame].c_str() : "", grasps,
                cam.name.c_str(), stored ? " (stored)" : "", v.speed, v.playing ? "" : " (paused)");
  v.window->SetTitle(title);
  v.overlay.hud = {title,
                   "space play/pause  <- -> step  up/down speed  [ ] jump  0-9 camera  "
                   "N nocs  W wire  H hands  G grasps  F frusta  I stored  P shot  Q quit  "
                   "click/drag the bar: scrub"};
  v.overlay.scrub = {v.frame, src.frames(), src.phase_starts()};
  return Status::Ok();
}

Status WriteScreenshot(const Viewer& v, const std::string& path) {
  return WritePngRgb(path, v.images.width, v.images.height,
                     std::vector<uint8_t>(v.images.rgb.begin(), v.images.rgb.end()));
}

StatusOr<Viewer> OpenViewer(const ViewArgs& a, GlfwWindow* window,
                            std::unique_ptr<GlfwWindow>* owned) {
  Viewer v;
  VRG_ASSIGN_OR_RETURN(v.source, ViewSource::Open(a.source, a.rig, a.lights));
  for (const std::string& note : v.source->notes())
    std::fprintf(stderr, "note: %s\n", note.c_str());
  VRG_ASSIGN_OR_RETURN(const FrameRecord first, v.source->ReadFrame(0));
  Box3d box;
  for (const Vec3f& p : first.positions) box.Extend(ToDouble(p));
  v.orbit.target = box.Center();
  v.window = window;
  RendererOptions ro;
  VRG_ASSIGN_OR_RETURN(
      v.renderer, GlRenderer::Create(std::move(*owned), v.source->garment(), v.source->sim(), ro));
  v.camera = a.camera;
  v.stored = a.stored;
  if (a.orbit.size() == 3) {
    v.orbit.yaw = a.orbit[0] * M_PI / 180, v.orbit.pitch = a.orbit[1] * M_PI / 180;
    v.orbit.distance = a.orbit[2];
  }
  const int cameras = static_cast<int>(v.source->cameras().size());
  if (v.camera >= cameras)
    return Status::InvalidArgument("--camera " + std::to_string(a.camera) + ": there are " +
                                   std::to_string(cameras) + " cameras");
  if (a.stored && !v.source->has_images())
    return Status::InvalidArgument("--stored: " + a.source + " is a recording, not a render store");
  return v;
}

int Run(const ViewArgs& a) {
  const bool scripted = a.screenshot_at >= 0;
  StatusOr<std::unique_ptr<GlfwWindow>> window =
      CreateGlfwWindow(a.width, a.height, "vrgarment view", /*visible=*/!scripted);
  if (!window.ok())
    return std::fprintf(stderr, "vrgarment: error: %s\n", window.status().message().c_str()), 1;
  GlfwWindow* w = window->get();
  StatusOr<Viewer> opened = OpenViewer(a, w, &*window);
  if (!opened.ok())
    return std::fprintf(stderr, "vrgarment: error: %s\n", opened.status().message().c_str()), 1;
  Viewer& v = *opened;
  if (scripted) {
    v.frame = std::min(a.screenshot_at, v.source->frames() - 1);
    const Status s = DrawFrame(v, a.width, a.height);
    const RgbImage shown =
        ComposeView(v.images, v.current_camera, v.current, v.source->cameras(), v.overlay);
    const Status out = !s.ok()           ? s
                       : a.with_overlays ? WritePngRgb(a.out, shown.width, shown.height, shown.rgb)
                                         : WriteScreenshot(v, a.out);
    if (!out.ok()) return std::fprintf(stderr, "vrgarment: error: %s\n", out.message().c_str()), 1;
    std::printf("%s: frame %lld through %s -> %s\n", a.source.c_str(),
                static_cast<long long>(v.frame),
                v.camera >= 0 ? v.source->cameras()[v.camera].name.c_str() : "free", a.out.c_str());
    return 0;
  }
  glfwSetWindowUserPointer(w->window(), &v);
  glfwSetKeyCallback(w->window(), OnKey);
  glfwSetCursorPosCallback(w->window(), OnCursor);
  glfwSetMouseButtonCallback(w->window(), OnButton);
  glfwSetScrollCallback(w->window(), OnScroll);
  double last = glfwGetTime();
  for (int64_t drawn = 0; !w->ShouldClose() && drawn != a.loop_frames; ++drawn) {
    const double now = glfwGetTime();
    if (v.playing) {
      v.clock_s += (now - last) * v.speed;
      v.frame = std::min<int64_t>(static_cast<int64_t>(v.clock_s * v.source->frame_rate_hz()),
                                  v.source->frames() - 1);
    }
    last = now;
    int fw = 0, fh = 0;
    w->FramebufferSize(&fw, &fh);
    const Status s = DrawFrame(v, std::max(fw, 16), std::max(fh, 16));
    if (!s.ok()) return std::fprintf(stderr, "vrgarment: error: %s\n", s.message().c_str()), 1;
    if (v.screenshot) {
      const std::string path = "view_" + v.source->name() + "_" + std::to_string(v.frame) + ".png";
      const Status st = WriteScreenshot(v, path);
      std::printf("%s\n", st.ok() ? ("screenshot: " + path).c_str() : st.message().c_str());
      v.screenshot = false;
    }
    ShowImage(ComposeView(v.images, v.current_camera, v.current, v.source->cameras(), v.overlay),
              fw, fh);
    w->SwapAndPoll();
  }
  return 0;
}

}  // namespace
}  // namespace vrg

int main(int argc, char** argv) {
  CLI::App app(
      "vrgarment view: play a recording, or a render store's group, in a window (GLFW, OpenGL "
      "3.3)");
  vrg::ViewArgs a;
  app.add_option("source", a.source,
                 "FILE.vrgrec, or STORE.zarr/GROUP (STORE.zarr alone if it holds one group): a "
                 "store plays its rendered frames through its own cameras")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--rig", a.rig,
                 "A recording's rig, whose cameras keys 1-9 look through (vrfolding, scanner or a "
                 "rig JSON); a store has its own")
      ->capture_default_str();
  app.add_option("--lights", a.lights, "Lights and materials (default, or a lights JSON file)")
      ->capture_default_str();
  app.add_option("--camera", a.camera,
                 "Start looking through rig camera K (0-based); -1 = the free camera")
      ->capture_default_str();
  app.add_option(
      "--screenshot-at", a.screenshot_at,
      "Render this frame (of a recording; of a store, its rendered frame K), write --out and "
      "exit (a hidden window; for scripts)");
  app.add_flag("--stored", a.stored,
               "A store's images as stored, through the rig camera (key I), not re-rendered");
  app.add_option("--out,-o", a.out, "PNG of --screenshot-at");
  app.add_option("--orbit", a.orbit,
                 "The free camera at start: YAW,PITCH (degrees) and DISTANCE (m) around the "
                 "garment")
      ->expected(3)
      ->delimiter(',');
  app.add_flag("--with-overlays", a.with_overlays,
               "--screenshot-at writes what the window shows (grasps, frusta, text), not the bare "
               "render");
  app.add_option("--loop-frames", a.loop_frames,
                 "Quit the interactive loop after drawing this many frames (for tests)");
  app.add_option("--width", a.width, "Window width (px)")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  app.add_option("--height", a.height, "Window height (px)")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  app.footer(
      "Keys: space play/pause, right/left step, up/down speed, home/end, [ ] jump 10 %, 0 free "
      "camera, 1-9 rig camera, N NOCS colours, W wireframe, H hands, G grasped vertices, F rig "
      "frusta, I a store's stored images, P screenshot, Q quit. Mouse: click or drag the bar at "
      "the bottom to scrub (yellow "
      "ticks: where a phase starts); elsewhere left drag orbits, right drag pans, wheel zooms. The "
      "heads-up text and the title show frame, time, phase, grasps.");
  CLI11_PARSE(app, argc, argv);
  if (a.screenshot_at >= 0 && a.out.empty()) {
    std::fprintf(stderr, "vrgarment: error: --screenshot-at needs --out\n");
    return 2;
  }
  return vrg::Run(a);
}
