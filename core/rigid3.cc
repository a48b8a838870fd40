#include "core/rigid3.h"

#include <cmath>

namespace vrg {

Quatd Quatd::FromAxisAngle(const Vec3d& axis, double angle_rad) {
  const Vec3d a = vrg::Normalized(axis);
  const double s = std::sin(angle_rad / 2);
  return {std::cos(angle_rad / 2), a.x * s, a.y * s, a.z * s};
}

Quatd Quatd::operator*(const Quatd& o) const {
  return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
          w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
}

Quatd Quatd::Normalized() const {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  return {w / n, x / n, y / n, z / n};
}

Vec3d Quatd::Rotate(const Vec3d& v) const {
  // v' = v + 2 w (q x v) + 2 q x (q x v), with q the vector part.
  const Vec3d q{x, y, z};
  const Vec3d t = Cross(q, v) * 2.0;
  return v + t * w + Cross(q, t);
}

Rigid3d Inverse(const Rigid3d& a_from_b) {
  const Quatd inv = a_from_b.rotation.Conjugate();
  return {inv, -inv.Rotate(a_from_b.translation)};
}

}  // namespace vrg
