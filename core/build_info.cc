#include "core/build_info.h"

#include "build_info_generated.h"

namespace vrg {

const BuildInfo& GetBuildInfo() {
  static const BuildInfo info = [] {
    BuildInfo b;
    b.version = VRG_VERSION;
    b.git_hash = VRG_GIT_HASH;
    b.build_type = VRG_BUILD_TYPE;
#if defined(__clang__)
    b.compiler = std::string("clang ") + __clang_version__;
#else
    b.compiler = std::string("GCC ") + __VERSION__;
#endif
    b.cxx_standard = static_cast<int>(__cplusplus / 100 % 100);
    return b;
  }();
  return info;
}

}  // namespace vrg
