#include "devices/bridge/glove.h"

#include <algorithm>
#include <cmath>
#include <complex>

namespace vrg {
namespace {

constexpr double kTipRadius = 0.008;  // as sim/cloth/hand_model.cc
constexpr double kJointRadius = 0.01;
constexpr double kPalmRadius = 0.03;
const Vec3d kBoneAxis(0, 0, -1);  // a bone's direction in its own frame
constexpr double kMaxBend = 2.0;  // rad per joint, a tight fist

// The first joint of each chain (thumb, index .. little) and its number of joints.
constexpr HandJoint kChainFirst[5] = {kThumbMetacarpal, kIndexMetacarpal, kMiddleMetacarpal,
                                      kRingMetacarpal, kLittleMetacarpal};

// x mirrored for a left hand (the skeleton is a right hand's).
Vec3d Mirror(HandSide side, const Vec3d& p) {
  return side == HandSide::kLeft ? Vec3d(-p.x, p.y, p.z) : p;
}

// The shortest rotation taking `from` onto `to` (unit vectors).
Quatd RotationBetween(const Vec3d& from, const Vec3d& to) {
  const double c = Dot(from, to);
  if (c < -1 + 1e-12) {  // opposite: any perpendicular axis
    Vec3d axis = Cross(from, Vec3d(1, 0, 0));
    if (Norm(axis) < 1e-6) axis = Cross(from, Vec3d(0, 1, 0));
    return Quatd::FromAxisAngle(axis / Norm(axis), M_PI);
  }
  const Vec3d a = Cross(from, to);
  Quatd q{1 + c, a.x, a.y, a.z};
  return q.Normalized();
}

// Directions of a chain of bones whose tip lands on `target` from `start`: every joint bent by
// the same angle in the plane of (target - start) and `curl` (towards the palm).
std::array<Vec3d, 3> ReachChain(const Vec3d& start, const Vec3d& target,
                                const std::array<double, 3>& length, const Vec3d& curl) {
  const Vec3d delta = target - start;
  const double r = Norm(delta);
  const Vec3d t = r > 1e-9 ? delta / r : kBoneAxis;
  Vec3d p = curl - t * Dot(curl, t);
  if (Norm(p) < 1e-9) p = Cross(t, Vec3d(1, 0, 0));
  p = p / Norm(p);
  // Planar chain: bone i at angle (i + 1) theta; its reach falls as theta grows.
  auto tip = [&](double theta) {
    std::complex<double> z = 0;
    for (int i = 0; i < 3; ++i) z += length[i] * std::polar(1.0, (i + 1) * theta);
    return z;
  };
  double lo = 0, hi = kMaxBend;
  if (std::abs(tip(0)) <= r) {
    hi = 0;  // out of reach: straight at the target
  } else if (std::abs(tip(kMaxBend)) >= r) {
    lo = kMaxBend;
  } else {
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (std::abs(tip(mid)) > r ? lo : hi) = mid;
    }
  }
  const double theta = 0.5 * (lo + hi);
  const double beta = std::arg(tip(theta));  // the tip's angle in the plane
  std::array<Vec3d, 3> d;
  for (int i = 0; i < 3; ++i) {
    const double a = (i + 1) * theta - beta;
    d[i] = t * std::cos(a) + p * std::sin(a);
  }
  return d;
}

}  // namespace

GloveSkeleton GloveSkeleton::Scaled(double scale) const {
  GloveSkeleton s = *this;
  s.thumb_base = s.thumb_base * scale;
  for (double& l : s.thumb_bones) l *= scale;
  for (int f = 0; f < 4; ++f) {
    s.finger_base[f] = s.finger_base[f] * scale;
    s.knuckle[f] = s.knuckle[f] * scale;
    for (double& l : s.finger_bones[f]) l *= scale;
  }
  return s;
}

HandInput HandFromGlove(const GloveState& glove, const Rigid3d& world_from_wrist, int64_t time_ns,
                        const GloveSkeleton& s) {
  HandInput h;
  h.time_ns = time_ns;
  h.active = glove.active;
  h.world_from_wrist = world_from_wrist;
  auto set = [&](int joint, const Vec3d& in_wrist, const Quatd& wrist_from_joint, double radius) {
    HandJointPose& j = h.joints[joint];
    j.world_from_joint = {world_from_wrist.rotation * wrist_from_joint,
                          world_from_wrist * in_wrist};
    j.radius_m = radius;
    j.position_valid = j.orientation_valid = j.tracked = glove.active;
  };
  const HandSide side = glove.side;
  set(kPalm, Mirror(side, {0, -0.01, -0.05}), Quatd(), kPalmRadius);
  set(kWrist, {0, 0, 0}, Quatd(), kJointRadius);
  // Thumb: metacarpal, proximal, distal joints each start a bone; the tip ends the last.
  Vec3d p = Mirror(side, s.thumb_base);
  for (int b = 0; b < 3; ++b) {
    const Quatd& q = glove.wrist_from_bone[b];
    set(kThumbMetacarpal + b, p, q, kJointRadius);
    p = p + q.Rotate(kBoneAxis) * s.thumb_bones[b];
  }
  set(kThumbTip, p, glove.wrist_from_bone[2], kTipRadius);
  for (int f = 0; f < 4; ++f) {
    const int first = kChainFirst[f + 1];
    const Vec3d base = Mirror(side, s.finger_base[f]), knuckle = Mirror(side, s.knuckle[f]);
    const Vec3d meta = knuckle - base;
    set(first, base, RotationBetween(kBoneAxis, meta / Norm(meta)), kJointRadius);
    p = knuckle;
    for (int b = 0; b < 3; ++b) {
      const Quatd& q = glove.wrist_from_bone[3 + 3 * f + b];
      set(first + 1 + b, p, q, kJointRadius);
      p = p + q.Rotate(kBoneAxis) * s.finger_bones[f][b];
    }
    set(first + 4, p, glove.wrist_from_bone[3 + 3 * f + 2], kTipRadius);
  }
  return h;
}

GloveState GloveFromHand(HandSide side, const HandInput& hand, const GloveSkeleton& s) {
  GloveState g;
  g.side = side;
  g.active = hand.active;
  const Rigid3d wrist_from_world = Inverse(hand.world_from_wrist);
  auto in_wrist = [&](int joint) {
    return wrist_from_world * hand.JointPosition(static_cast<HandJoint>(joint));
  };
  const Vec3d palm_dir(0, -1, 0);  // fingers curl towards the palm
  const std::array<Vec3d, 3> thumb =
      ReachChain(Mirror(side, s.thumb_base), in_wrist(kThumbTip), s.thumb_bones, palm_dir);
  for (int b = 0; b < 3; ++b) g.wrist_from_bone[b] = RotationBetween(kBoneAxis, thumb[b]);
  for (int f = 0; f < 4; ++f) {
    const std::array<Vec3d, 3> d = ReachChain(
        Mirror(side, s.knuckle[f]), in_wrist(kChainFirst[f + 1] + 4), s.finger_bones[f], palm_dir);
    for (int b = 0; b < 3; ++b) g.wrist_from_bone[3 + 3 * f + b] = RotationBetween(kBoneAxis, d[b]);
  }
  return g;
}

}  // namespace vrg
