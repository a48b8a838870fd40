#include "sim/garment/canonical_box.h"

#include "sim/garment/garment_outline.h"
#include "sim/garment/garment_params.h"

namespace vrg {

Box3d CanonicalBox(Category category) {
  // ParamRangeBox rounded outwards to whole centimetres, with at least 4 mm of margin so float
  // rounding keeps every vertex inside. x is symmetric because every pattern is.
  const double y = kMaxLayerGapM / 2;
  switch (category) {
    case Category::kTshirt:
      return {{-0.95, -y, -0.01}, {0.95, y, 0.79}};
    case Category::kTrousers:
      return {{-0.36, -y, -0.02}, {0.36, y, 1.09}};
    case Category::kTop:
      return {{-0.31, -y, -0.01}, {0.31, y, 0.71}};
    case Category::kSkirt:
      return {{-0.51, -y, -0.01}, {0.51, y, 0.80}};
  }
  return {};
}

Box3d ParamRangeBox(Category category) {
  const std::vector<ParamSpec>& specs = ParamSpecs(category);
  Box3d box;
  const size_t n = specs.size();
  for (uint64_t mask = 0; mask < (uint64_t{1} << n); ++mask) {
    GarmentParams p;
    for (size_t i = 0; i < n; ++i) p[specs[i].name] = (mask >> i) & 1 ? specs[i].max : specs[i].min;
    const Outline outline = BuildOutline(category, p, 0.01);
    for (const Vec2d& q : outline.points) {
      box.Extend(Vec3d(q.x, -kMaxLayerGapM / 2, q.y));
      box.Extend(Vec3d(q.x, kMaxLayerGapM / 2, q.y));
    }
  }
  return box;
}

}  // namespace vrg
