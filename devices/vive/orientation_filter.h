// A gravity-referenced 3-DoF orientation filter for an IMU (Mahony et al. 2008's complementary
// filter on SO(3)): integrates the gyroscope and pulls the estimated "up" towards the
// accelerometer's (at rest an accelerometer measures +g, up) with a proportional and an integral
// gain, so tilt does not drift and the gyro bias across gravity is learnt; while the device is
// still, the whole bias (yaw included) is learnt from the mean gyro reading. Yaw has no absolute
// reference (no magnetometer). World frame: the recorder's, y up.
#pragma once

#include <cstdint>

#include "core/rigid3.h"
#include "core/status.h"

namespace vrg {

struct OrientationFilterOptions {
  double kp = 2.0;   // proportional gain on the tilt error (1/s)
  double ki = 0.05;  // integral gain: gyro bias learning (1/s^2)
  // Accelerometer readings whose magnitude is further than this fraction from g are not used
  // (the device is accelerating: they do not point up).
  double accel_band = 0.15;
  // Zero-velocity bias update: while the gyro reads below this (rad/s) and the accelerometer is
  // within 2 % of g for more than 0.5 s, the device is taken to be still and the bias estimate
  // moves (time constant 2 s) to the mean gyro reading, yaw included. 0 disables.
  double still_rate_radps = 0.05;
  Status Check() const;
};

class OrientationFilter {
 public:
  explicit OrientationFilter(const OrientationFilterOptions& options = {}) : o_(options) {}

  // One sample in the IMU's own axes: angular rate (rad/s) and specific force (m/s^2) at device
  // time t_ns (strictly increasing; older samples are ignored). The first sample with a usable
  // accelerometer reading sets the initial tilt (yaw 0).
  void Update(int64_t t_ns, const Vec3d& gyro_radps, const Vec3d& accel_mps2);

  bool initialized() const { return initialized_; }
  const Quatd& world_from_imu() const { return q_; }
  // The gyro bias learnt so far (rad/s, IMU axes): the integral term, negated.
  Vec3d gyro_bias() const { return Vec3d(0, 0, 0) - integral_; }
  // Angle between the estimated up and the last usable accelerometer reading (rad).
  double tilt_error_rad() const { return tilt_error_rad_; }

 private:
  OrientationFilterOptions o_;
  bool initialized_ = false;
  int64_t last_ns_ = 0;
  Quatd q_;
  Vec3d integral_{0, 0, 0};
  double tilt_error_rad_ = 0;
  double still_s_ = 0;         // how long the device has looked still
  Vec3d still_mean_{0, 0, 0};  // running mean of the gyro while still
};

}  // namespace vrg
