// What built this binary: version, git hash, build type, compiler. Recordings and dataset
// manifests store it so that an output can be traced back to the code that made it.
#pragma once

#include <string>

namespace vrg {

struct BuildInfo {
  std::string version;     // project version, e.g. "0.1.0"
  std::string git_hash;    // 12 hex digits, "-dirty" with uncommitted changes, or "unknown"
  std::string build_type;  // CMake build type, e.g. "Release"
  std::string compiler;    // e.g. "GCC 12.2.0"
  int cxx_standard = 0;    // e.g. 17
};

const BuildInfo& GetBuildInfo();

}  // namespace vrg
