#include "core/rigid3.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vrg {
namespace {

void ExpectNear(const Vec3d& a, const Vec3d& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Rigid3Test, RotationAboutZ) {
  const Quatd q = Quatd::FromAxisAngle({0, 0, 1}, M_PI / 2);
  ExpectNear(q.Rotate({1, 0, 0}), {0, 1, 0});
}

TEST(Rigid3Test, ComposeAndInverseFollowNames) {
  const Rigid3d world_from_canonical{Quatd::FromAxisAngle({1, 0, 0}, -M_PI / 2), {0, 0.569, 0}};
  const Rigid3d cam_from_world{Quatd::FromAxisAngle({0, 1, 0}, 0.3), {0.1, -0.2, 1.5}};
  const Rigid3d cam_from_canonical = cam_from_world * world_from_canonical;
  const Vec3d p{0.2, -0.05, 0.4};
  ExpectNear(cam_from_canonical * p, cam_from_world * (world_from_canonical * p));
  ExpectNear(Inverse(world_from_canonical) * (world_from_canonical * p), p);
  // z-up canonical to y-up world: canonical +z (up) becomes world +y.
  ExpectNear(world_from_canonical.rotation.Rotate({0, 0, 1}), {0, 1, 0});
}

}  // namespace
}  // namespace vrg
