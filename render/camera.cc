#include "render/camera.h"

#include <cmath>

namespace vrg {

Vec3d Camera::CenterInWorld() const { return Inverse(cam_from_world).translation; }

Vec3d Camera::RayDirection(double u, double v) const {
  const Vec3d d_cam((u - cx) / fx, (v - cy) / fy, 1.0);
  return cam_from_world.rotation.Conjugate().Rotate(d_cam);
}

Vec3d Camera::Project(const Vec3d& world) const {
  const Vec3d p = cam_from_world * world;
  return {fx * p.x / p.z + cx, fy * p.y / p.z + cy, p.z};
}

void RotationToMatrix(const Quatd& q, double m[9]) {
  const Vec3d ex = q.Rotate({1, 0, 0}), ey = q.Rotate({0, 1, 0}), ez = q.Rotate({0, 0, 1});
  // Columns are the rotated axes.
  m[0] = ex.x, m[1] = ey.x, m[2] = ez.x;
  m[3] = ex.y, m[4] = ey.y, m[5] = ez.y;
  m[6] = ex.z, m[7] = ey.z, m[8] = ez.z;
}

Quatd MatrixToRotation(const double m[9]) {
  // Shepperd's method.
  const double tr = m[0] + m[4] + m[8];
  Quatd q;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    q = {0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s};
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const double s = std::sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
    q = {(m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s};
  } else if (m[4] > m[8]) {
    const double s = std::sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
    q = {(m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
    q = {(m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s};
  }
  return q.Normalized();
}

Rigid3d LookAt(const Vec3d& eye, const Vec3d& target, const Vec3d& up) {
  // Camera axes in world: z forward, x right, y down.
  Vec3d z = target - eye;
  z = z / Norm(z);
  Vec3d x = Cross(z, up);
  if (Norm(x) < 1e-9) x = Cross(z, Vec3d(1, 0, 0));
  x = x / Norm(x);
  const Vec3d y = Cross(z, x);
  // world_from_cam has columns x, y, z.
  const double m[9] = {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z};
  Rigid3d world_from_cam;
  world_from_cam.rotation = MatrixToRotation(m);
  world_from_cam.translation = eye;
  return Inverse(world_from_cam);
}

}  // namespace vrg
