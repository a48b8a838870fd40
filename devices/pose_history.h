// "Where was this device at time t?": a fixed-size history of timestamped poses per device
// (Monado's m_relation_history idea). Queries inside the history interpolate between the two
// neighbouring samples (linear position, slerp orientation); queries after the newest sample
// predict forward with its velocity (or the last two samples' motion), up to a limit; anything
// else is answered as unknown. Preallocated; no allocation per sample.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rigid3.h"

namespace vrg {

struct PoseSample {
  int64_t time_ns = 0;  // host monotonic
  Rigid3d world_from_device;
  Vec3d linear_velocity_mps;
  Vec3d angular_velocity_radps;
  bool velocity_valid = false;
};

enum class PoseQuery { kUnknown, kExact, kInterpolated, kPredicted };
const char* PoseQueryName(PoseQuery kind);

class PoseHistory {
 public:
  // Keeps the newest `capacity` samples; predicts at most `max_prediction_ns` past the newest.
  explicit PoseHistory(size_t capacity = 256, int64_t max_prediction_ns = 50'000'000);

  // Samples must come in time order; an older or equal timestamp replaces nothing and returns
  // false (a late or duplicate sample).
  bool Push(const PoseSample& sample);

  PoseQuery Query(int64_t time_ns, Rigid3d* world_from_device) const;
  size_t size() const { return count_; }
  int64_t newest_ns() const;  // -1 when empty
  void Clear() { count_ = 0; }

 private:
  const PoseSample& At(size_t i) const;  // 0 = oldest
  std::vector<PoseSample> ring_;
  size_t start_ = 0, count_ = 0;
  int64_t max_prediction_ns_;
};

// Spherical linear interpolation, shortest path; u in [0, 1].
Quatd Slerp(const Quatd& a, const Quatd& b, double u);

}  // namespace vrg
