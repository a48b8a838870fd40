#include <CGAL/version.h>
#include <OpenEXR/OpenEXRConfig.h>
#include <embree3/rtcore_config.h>

#include <string>

#include "apps/commands.h"
#include "core/build_info.h"
#include "render/gl/osmesa/osmesa_context.h"
#include "sim/cloth/bullet_cloth.h"

namespace vrg {

std::string VersionString() {
  const BuildInfo& b = GetBuildInfo();
  std::string s = "vrgarment " + b.version + " (git " + b.git_hash + ", " + b.build_type + ")\n";
  s += "  built with " + b.compiler + ", C++" + std::to_string(b.cxx_standard) + "\n";
  s += "  Bullet " + BulletVersion() +
       ", Embree " RTC_VERSION_STRING ", OpenEXR " OPENEXR_VERSION_STRING
       ", CGAL " CGAL_VERSION_STR;
  s += "\n  OpenGL backend: " + DescribeOsMesaGl();
  return s;
}

}  // namespace vrg
