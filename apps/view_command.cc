// `vrgarment view`: the GLFW viewer is its own executable (it links libGL, which must not meet
// this binary's OSMesa), so the command runs `vrgarment-view` from this binary's folder.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <memory>

#include "apps/commands.h"

namespace vrg {

void AddViewCommand(CLI::App* app, int* exit_code) {
  CLI::App* v = app->add_subcommand(
      "view",
      "Play a recording, or a render store's group, in a window (GLFW, OpenGL): play, pause, "
      "step, scrub, orbit or look through a rig camera, NOCS colours, wireframe, a store's "
      "images as stored; `--screenshot-at F --out PNG` for scripts. "
      "Needs a display (DISPLAY); `vrgarment view --help` lists the keys");
  v->prefix_command();
  v->set_help_flag();  // --help goes to the viewer
  v->callback([v, exit_code] {
    char self[PATH_MAX] = {};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    const std::string viewer =
        (n > 0 ? std::filesystem::path(std::string(self, n)).parent_path() : ".") /
        "vrgarment-view";
    std::vector<std::string> args = v->remaining();
    std::vector<char*> argv = {const_cast<char*>(viewer.c_str())};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(viewer.c_str(), argv.data());
    *exit_code = ReportError(viewer + ": cannot run the viewer (" + std::strerror(errno) + ")");
  });
}

}  // namespace vrg
