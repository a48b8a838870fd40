// A pinhole camera in the OpenCV convention, the one pixel convention of every render output:
// x right, y down, z forward; pixel (u, v) is the pixel *centre* with the top-left pixel's centre
// at (0, 0); K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]; depth is z along the optical axis (m).
// Extrinsics are cam_from_world (world: metres, y-up).
#pragma once

#include <string>

#include "core/rigid3.h"

namespace vrg {

struct Camera {
  std::string name;
  double fx = 600, fy = 600, cx = 319.5, cy = 239.5;  // pixels
  int width = 640, height = 480;
  Rigid3d cam_from_world;
  double near_m = 0.05, far_m = 10;  // hits outside [near, far] are no hit

  Vec3d CenterInWorld() const;
  // The world direction of the ray through pixel (u, v), scaled so that its camera-frame z is 1:
  // a hit at ray parameter t has z-depth t.
  Vec3d RayDirection(double u, double v) const;
  // Pixel coordinates and z-depth of a world point (z <= 0: behind the camera).
  Vec3d Project(const Vec3d& world) const;
};

// cam_from_world for a camera at `eye` looking at `target` with `up` the image's up (OpenCV: the
// image y axis points along -up).
Rigid3d LookAt(const Vec3d& eye, const Vec3d& target, const Vec3d& up);

// Rotation as a 3x3 row-major matrix and back (for rig JSON's "R").
void RotationToMatrix(const Quatd& q, double m[9]);
Quatd MatrixToRotation(const double m[9]);

}  // namespace vrg
