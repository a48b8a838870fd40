#include "sim/garment/canonical_box.h"

#include "sim/garment/garment_generator.h"
#include "sim/garment/garment_params.h"

namespace vrg {

Box3d CanonicalBox(Category category) {
  // The worn shapes' extents over 100 seeds and the parameter extremes (WornRangeBox at 600 and
  // 2,000 vertices), rounded outwards to whole centimetres with at least 6 mm of margin. x and y
  // are symmetric because every pattern and body is.
  switch (category) {
    case Category::kTshirt:
      return {{-0.93, -0.16, -0.01}, {0.93, 0.16, 0.76}};
    case Category::kTrousers:
      return {{-0.34, -0.14, -0.01}, {0.34, 0.14, 1.09}};
    case Category::kTop:
      return {{-0.26, -0.15, -0.01}, {0.26, 0.15, 0.68}};
    case Category::kSkirt:
      return {{-0.47, -0.13, -0.01}, {0.47, 0.13, 0.79}};
  }
  return {};
}

StatusOr<Box3d> WornRangeBox(Category category, int target_vertices) {
  const std::vector<ParamSpec>& specs = ParamSpecs(category);
  auto at = [&](double t) {
    GarmentParams p;
    for (const ParamSpec& s : specs)
      p[s.name] = s.unit == "flag" ? (t > 0.5) : s.min + t * (s.max - s.min);
    return p;
  };
  std::vector<GarmentParams> settings = {at(0), at(1)};
  for (const ParamSpec& s : specs) {
    GarmentParams low = at(1), high = at(0);
    low[s.name] = s.min, high[s.name] = s.max;
    settings.push_back(low), settings.push_back(high);
  }
  Box3d box;
  for (const GarmentParams& p : settings) {
    GarmentOptions o;
    o.category = category;
    o.target_vertices = target_vertices;
    o.overrides = p;
    VRG_ASSIGN_OR_RETURN(const GarmentAsset g, MakeProceduralGarment(o));
    for (const Vec3f& q : g.worn_positions) box.Extend(ToDouble(q));
  }
  return box;
}

}  // namespace vrg
