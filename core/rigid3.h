// Rigid transforms, named `target_from_source` everywhere: `world_from_canonical` maps points
// given in the canonical (garment rest) frame into the world frame, so
//   p_world = world_from_canonical * p_canonical,
//   cam_from_world = Inverse(world_from_cam),
//   a_from_c = a_from_b * b_from_c   (names chain: the inner letters cancel).
// Rotations are unit quaternions (w, x, y, z), Hamilton convention; translations are in metres.
#pragma once

#include "core/vec.h"

namespace vrg {

struct Quatd {
  double w = 1, x = 0, y = 0, z = 0;

  static Quatd Identity() { return {}; }
  // Rotation by `angle_rad` about the (not necessarily unit) `axis`.
  static Quatd FromAxisAngle(const Vec3d& axis, double angle_rad);

  Quatd operator*(const Quatd& o) const;
  Quatd Conjugate() const { return {w, -x, -y, -z}; }
  Quatd Normalized() const;
  Vec3d Rotate(const Vec3d& v) const;
};

struct Rigid3d {
  Quatd rotation;
  Vec3d translation;

  static Rigid3d Identity() { return {}; }
  Vec3d operator*(const Vec3d& p) const { return rotation.Rotate(p) + translation; }
  // (a_from_b * b_from_c) = a_from_c.
  Rigid3d operator*(const Rigid3d& b_from_c) const {
    return {rotation * b_from_c.rotation, rotation.Rotate(b_from_c.translation) + translation};
  }
};

// b_from_a for a given a_from_b.
Rigid3d Inverse(const Rigid3d& a_from_b);

}  // namespace vrg
