#include "sim/model/garment_asset.h"

namespace vrg {

Vec3f ComputeNocs(const Vec3f& rest_position, const Box3d& canonical_box) {
  const Vec3d c = canonical_box.Center();
  const double s = 1.0 / canonical_box.MaxEdge();
  const Vec3d p = ToDouble(rest_position);
  return ToFloat((p - c) * s + Vec3d(0.5, 0.5, 0.5));
}

std::vector<Vec3f> ComputeNocs(const std::vector<Vec3f>& rest_positions,
                               const Box3d& canonical_box) {
  std::vector<Vec3f> nocs;
  nocs.reserve(rest_positions.size());
  for (const Vec3f& p : rest_positions) nocs.push_back(ComputeNocs(p, canonical_box));
  return nocs;
}

}  // namespace vrg
