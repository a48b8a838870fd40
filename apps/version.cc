#include <CGAL/version.h>
#include <LinearMath/btScalar.h>
#include <OpenEXR/OpenEXRConfig.h>
#include <embree3/rtcore_config.h>

#include <string>

#include "apps/commands.h"
#include "build_info.h"

namespace vrg {

std::string VersionString() {
  const int bullet = btGetVersion();
  std::string s = "vrgarment " VRG_VERSION " (git " VRG_GIT_HASH ", " VRG_BUILD_TYPE ")\n";
#if defined(__clang__)
  const std::string compiler = std::string("clang ") + __clang_version__;
#else
  const std::string compiler = std::string("GCC ") + __VERSION__;
#endif
  s += "  built with " + compiler + ", C++" + std::to_string(__cplusplus / 100 % 100) + "\n";
  s += "  Bullet " + std::to_string(bullet / 100) + "." + std::to_string(bullet % 100) +
       ", Embree " RTC_VERSION_STRING ", OpenEXR " OPENEXR_VERSION_STRING
       ", CGAL " CGAL_VERSION_STR;
  return s;
}

}  // namespace vrg
