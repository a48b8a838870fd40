#include "render/fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/random.h"

namespace vrg {

void FusePointCloud(const std::vector<Camera>& cameras, const std::vector<ViewImages>& views,
                    const FusionOptions& o, uint64_t frame_key, FusedCloud* out) {
  using Ref = std::array<uint32_t, 2>;  // view, pixel
  std::vector<Ref>& refs = out->scratch;
  refs.clear();
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewImages& img = views[v];
    for (size_t px = 0; px < img.mask.size(); ++px) {
      const uint8_t m = img.mask[px];
      const bool keep = m == kMaskGarment || (o.include_table && m == kMaskTable) ||
                        (o.include_hands && (m == kMaskLeftHand || m == kMaskRightHand));
      if (keep) refs.push_back({static_cast<uint32_t>(v), static_cast<uint32_t>(px)});
    }
  }
  out->candidates = static_cast<int64_t>(refs.size());
  if (o.max_points > 0 && refs.size() > static_cast<size_t>(o.max_points)) {
    // Partial Fisher-Yates with the pinned RNG, then back into view/pixel order.
    Rng rng = Rng(o.seed).Fork(frame_key);
    const size_t k = static_cast<size_t>(o.max_points);
    for (size_t i = 0; i < k; ++i) {
      const size_t j = i + static_cast<size_t>(rng.UniformInt(refs.size() - i));
      std::swap(refs[i], refs[j]);
    }
    refs.resize(k);
    std::sort(refs.begin(), refs.end());
  }
  const size_t n = refs.size();
  out->points.resize(n);
  out->nocs.resize(n);
  out->rgb.resize(n);
  out->cls.resize(n);
  out->view.resize(n);
  out->view_counts.assign(views.size(), 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < n; ++i) {
    const uint32_t rv = refs[i][0], rp = refs[i][1];
    const ViewImages& img = views[rv];
    const Camera& cam = cameras[rv];
    const int u = static_cast<int>(rp % static_cast<uint32_t>(img.width));
    const int v = static_cast<int>(rp / static_cast<uint32_t>(img.width));
    const Vec3d p =
        cam.CenterInWorld() + cam.RayDirection(u, v) * static_cast<double>(img.depth[rp]);
    out->points[i] = ToFloat(p);
    const uint8_t m = img.mask[rp];
    out->cls[i] = m == kMaskGarment ? static_cast<uint8_t>(kPointGarment) : m;
    out->nocs[i] = m == kMaskGarment
                       ? Vec3f(img.nocs[3 * rp], img.nocs[3 * rp + 1], img.nocs[3 * rp + 2])
                       : Vec3f(nan, nan, nan);
    out->rgb[i] = {img.rgb[3 * rp], img.rgb[3 * rp + 1], img.rgb[3 * rp + 2]};
    out->view[i] = static_cast<uint8_t>(rv);
    ++out->view_counts[rv];
  }
}

}  // namespace vrg
