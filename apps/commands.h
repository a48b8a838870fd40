// Subcommand groups of the `vrgarment` binary. Each Add*Commands registers a group on the CLI
// and its callbacks set the process exit code through `exit_code`.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace vrg {

// "vrgarment 0.1.0 (git abc123)" plus the versions of the libraries it was built against.
std::string VersionString();

void AddGarmentCommands(CLI::App* app, int* exit_code);
void AddSimCommands(CLI::App* app, int* exit_code);
void AddRecordingCommands(CLI::App* app, int* exit_code);
void AddRenderCommands(CLI::App* app, int* exit_code);
void AddDatasetCommands(CLI::App* app, int* exit_code);
void AddValidateCommands(CLI::App* app, int* exit_code);
void AddDevicesCommands(CLI::App* app, int* exit_code);

// Prints "vrgarment: error: MESSAGE" to stderr and returns the exit code for a failed command.
int ReportError(const std::string& message);
// `vrgarment view`: runs the viewer executable beside this one (vrgarment-view).
void AddViewCommand(CLI::App* app, int* exit_code);

}  // namespace vrg
