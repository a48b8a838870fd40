#include "devices/pose_history.h"

#include <algorithm>
#include <cmath>

namespace vrg {

const char* PoseQueryName(PoseQuery kind) {
  switch (kind) {
    case PoseQuery::kUnknown:
      return "unknown";
    case PoseQuery::kExact:
      return "exact";
    case PoseQuery::kInterpolated:
      return "interpolated";
    case PoseQuery::kPredicted:
      return "predicted";
  }
  return "?";
}

Quatd Slerp(const Quatd& a, const Quatd& b_in, double u) {
  Quatd b = b_in;
  double dot = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (dot < 0) {
    b = {-b.w, -b.x, -b.y, -b.z};
    dot = -dot;
  }
  double wa = 1 - u, wb = u;
  if (dot < 0.9995) {
    const double theta = std::acos(std::min(1.0, dot));
    const double s = std::sin(theta);
    wa = std::sin((1 - u) * theta) / s;
    wb = std::sin(u * theta) / s;
  }
  return Quatd{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z}
      .Normalized();
}

PoseHistory::PoseHistory(size_t capacity, int64_t max_prediction_ns)
    : ring_(std::max<size_t>(capacity, 2)), max_prediction_ns_(max_prediction_ns) {}

const PoseSample& PoseHistory::At(size_t i) const { return ring_[(start_ + i) % ring_.size()]; }

bool PoseHistory::Push(const PoseSample& sample) {
  if (count_ > 0 && sample.time_ns <= At(count_ - 1).time_ns) return false;
  if (count_ < ring_.size()) {
    ring_[(start_ + count_) % ring_.size()] = sample;
    ++count_;
  } else {
    ring_[start_] = sample;
    start_ = (start_ + 1) % ring_.size();
  }
  return true;
}

int64_t PoseHistory::newest_ns() const { return count_ ? At(count_ - 1).time_ns : -1; }

PoseQuery PoseHistory::Query(int64_t t, Rigid3d* out) const {
  if (count_ == 0 || t < At(0).time_ns) return PoseQuery::kUnknown;
  const PoseSample& newest = At(count_ - 1);
  if (t > newest.time_ns) {
    const int64_t ahead = t - newest.time_ns;
    if (ahead > max_prediction_ns_) return PoseQuery::kUnknown;
    const double dt = ahead * 1e-9;
    Vec3d v = newest.linear_velocity_mps, w = newest.angular_velocity_radps;
    if (!newest.velocity_valid) {
      if (count_ < 2) {
        *out = newest.world_from_device;  // hold the only sample
        return PoseQuery::kPredicted;
      }
      // Finite differences of the last two samples.
      const PoseSample& prev = At(count_ - 2);
      const double span = (newest.time_ns - prev.time_ns) * 1e-9;
      v = (newest.world_from_device.translation - prev.world_from_device.translation) / span;
      const Quatd dq =
          newest.world_from_device.rotation * prev.world_from_device.rotation.Conjugate();
      const double angle = 2 * std::acos(std::clamp(std::abs(dq.w), 0.0, 1.0));
      const Vec3d axis(dq.x, dq.y, dq.z);
      const double s = Norm(axis);
      w = s > 1e-12 ? axis * ((dq.w < 0 ? -1.0 : 1.0) * angle / (s * span)) : Vec3d(0, 0, 0);
    }
    out->translation = newest.world_from_device.translation + v * dt;
    const double rate = Norm(w);
    out->rotation =
        rate > 0
            ? (Quatd::FromAxisAngle(w, rate * dt) * newest.world_from_device.rotation).Normalized()
            : newest.world_from_device.rotation;
    return PoseQuery::kPredicted;
  }
  // Binary search for the first sample at or after t.
  size_t lo = 0, hi = count_ - 1;
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (At(mid).time_ns < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const PoseSample& b = At(lo);
  if (b.time_ns == t) {
    *out = b.world_from_device;
    return PoseQuery::kExact;
  }
  const PoseSample& a = At(lo - 1);
  const double u = static_cast<double>(t - a.time_ns) / static_cast<double>(b.time_ns - a.time_ns);
  out->translation = a.world_from_device.translation +
                     (b.world_from_device.translation - a.world_from_device.translation) * u;
  out->rotation = Slerp(a.world_from_device.rotation, b.world_from_device.rotation, u);
  return PoseQuery::kInterpolated;
}

}  // namespace vrg
