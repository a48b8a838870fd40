#include "devices/vive/orientation_filter.h"

#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace vrg {
namespace {

constexpr double kGravity = 9.80665;

// The rotation taking unit vector a onto unit vector b (shortest arc).
Quatd FromTo(const Vec3d& a, const Vec3d& b) {
  const Vec3d axis = Cross(a, b);
  const double c = std::clamp(Dot(a, b), -1.0, 1.0);
  if (Norm(axis) < 1e-12) {
    if (c > 0) return Quatd();
    // Opposite: any perpendicular axis.
    const Vec3d p = std::abs(a.x) < 0.9 ? Cross(a, Vec3d(1, 0, 0)) : Cross(a, Vec3d(0, 1, 0));
    return Quatd::FromAxisAngle(p, M_PI);
  }
  return Quatd::FromAxisAngle(axis, std::acos(c));
}

}  // namespace

Status OrientationFilterOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOptionRange("OrientationFilterOptions.kp", kp, 0, 100));
  VRG_RETURN_IF_ERROR(CheckOptionRange("OrientationFilterOptions.ki", ki, 0, 100));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("OrientationFilterOptions.still_rate_radps", still_rate_radps, 0, 1));
  return CheckOptionRange("OrientationFilterOptions.accel_band", accel_band, 0, 1);
}

void OrientationFilter::Update(int64_t t_ns, const Vec3d& gyro, const Vec3d& accel) {
  const double a_norm = Norm(accel);
  const bool usable = a_norm > 0 && std::abs(a_norm - kGravity) <= o_.accel_band * kGravity;
  if (!initialized_) {
    if (!usable) return;
    q_ = FromTo(accel / a_norm, Vec3d(0, 1, 0));
    initialized_ = true;
    last_ns_ = t_ns;
    return;
  }
  if (t_ns <= last_ns_) return;
  const double dt = (t_ns - last_ns_) * 1e-9;
  last_ns_ = t_ns;
  // Zero-velocity update: a still device's gyro reads its bias.
  const bool still = o_.still_rate_radps > 0 && Norm(gyro) < o_.still_rate_radps &&
                     std::abs(a_norm - kGravity) < 0.02 * kGravity;
  if (still) {
    still_mean_ = still_s_ == 0 ? gyro : still_mean_ + (gyro - still_mean_) * std::min(1.0, dt);
    still_s_ += dt;
    if (still_s_ > 0.5) {
      const Vec3d target = Vec3d(0, 0, 0) - still_mean_;  // integral_ is minus the bias
      integral_ += (target - integral_) * std::min(1.0, dt / 2.0);
    }
  } else {
    still_s_ = 0;
  }
  Vec3d omega = gyro;
  if (usable) {
    // Estimated up in the IMU frame vs the measured one; their cross product is the rotation
    // (IMU frame) that would bring the estimate onto the measurement.
    const Vec3d up_est = q_.Conjugate().Rotate(Vec3d(0, 1, 0));
    const Vec3d up_meas = accel / a_norm;
    const Vec3d e = Cross(up_meas, up_est);
    tilt_error_rad_ = std::acos(std::clamp(Dot(up_meas, up_est), -1.0, 1.0));
    integral_ += e * (o_.ki * dt);
    omega += e * o_.kp + integral_;
  }
  const double rate = Norm(omega);
  if (rate > 0) q_ = (q_ * Quatd::FromAxisAngle(omega, rate * dt)).Normalized();
}

}  // namespace vrg
