// vrgarment: one binary, subcommands per stage (COLMAP-style). Parsing lives here and in the
// *_commands.cc files; the work lives in the libraries.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <new>

#include "apps/commands.h"

namespace vrg {

int ReportError(const std::string& message) {
  std::cerr << "vrgarment: error: " << message << "\n";
  return 1;
}

}  // namespace vrg

int main(int argc, char** argv) {
  CLI::App app{
      "VR-Garment: record people manipulating virtual garments in VR and turn the recordings "
      "into labelled 3D datasets (VR-Folding layout).",
      "vrgarment"};
  app.set_version_flag("--version", vrg::VersionString(),
                       "Print the version, git hash and library versions, then exit");
  app.require_subcommand(1);
  app.footer(
      "Run `vrgarment COMMAND --help` for the options of a command.\n"
      "Examples:\n"
      "  vrgarment garment make --category Tshirt --seed 7 --out shirt.glb\n"
      "  vrgarment garment info shirt.glb --json\n"
      "  vrgarment simulate --category Tshirt --scenario lift\n"
      "  vrgarment record --task folding --category Tshirt --instances 4 --seed 1 --out "
      "recordings\n"
      "  vrgarment recording info recordings/folding_Tshirt_000001.vrgrec\n"
      "  vrgarment render recordings/*.vrgrec --rig vrfolding --out renders.zarr --fps 10\n"
      "  vrgarment view recordings/folding_Tshirt_000001.vrgrec\n"
      "  vrgarment export vrfolding renders.zarr --out dataset.zarr && vrgarment split "
      "dataset.zarr");
  int exit_code = 0;
  vrg::AddGarmentCommands(&app, &exit_code);
  vrg::AddSimCommands(&app, &exit_code);
  vrg::AddRecordingCommands(&app, &exit_code);
  vrg::AddRenderCommands(&app, &exit_code);
  vrg::AddDatasetCommands(&app, &exit_code);
  vrg::AddValidateCommands(&app, &exit_code);
  vrg::AddDevicesCommands(&app, &exit_code);
  vrg::AddViewCommand(&app, &exit_code);
  // A write past `ulimit -f` must fail with EFBIG ("File too large") where it happens, so the
  // stage reports it and cleans up, instead of the process dying of SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; usage errors print the message (and a hint) and exit 2.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const std::bad_alloc&) {
    // The last line of defence: stages size their allocations from checked inputs, but memory
    // limits (ulimit -v, cgroups) can still refuse one.
    std::fprintf(stderr, "vrgarment: error: out of memory (an allocation was refused)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vrgarment: error: internal error: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
