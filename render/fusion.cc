#include "render/fusion.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/random.h"

namespace vrg {

void FusePointCloud(const std::vector<Camera>& cameras, const std::vector<ViewImages>& views,
                    const FusionOptions& o, uint64_t frame_key, FusedCloud* out) {
  using Ref = std::array<uint32_t, 2>;  // view, pixel
  // The candidates of each view (scanned in parallel), then concatenated in view order.
  out->per_view.resize(views.size());
  tbb::parallel_for(size_t{0}, views.size(), [&](size_t v) {
    std::vector<Ref>& r = out->per_view[v];
    r.clear();
    const ViewImages& img = views[v];
    for (size_t px = 0; px < img.mask.size(); ++px) {
      const uint8_t m = img.mask[px];
      const bool keep = m == kMaskGarment || (o.include_table && m == kMaskTable) ||
                        (o.include_hands && (m == kMaskLeftHand || m == kMaskRightHand));
      if (keep) r.push_back({static_cast<uint32_t>(v), static_cast<uint32_t>(px)});
    }
  });
  std::vector<Ref>& refs = out->scratch;
  refs.clear();
  for (const std::vector<Ref>& r : out->per_view) refs.insert(refs.end(), r.begin(), r.end());
  out->candidates = static_cast<int64_t>(refs.size());
  if (o.max_points > 0 && refs.size() > static_cast<size_t>(o.max_points)) {
    // A partial Fisher-Yates over candidate indices with the pinned RNG chooses the subset; the
    // kept candidates are then gathered in view/pixel order (a mark pass, not a sort).
    Rng rng = Rng(o.seed).Fork(frame_key);
    const size_t k = static_cast<size_t>(o.max_points);
    std::vector<uint32_t>& idx = out->index_scratch;
    idx.resize(refs.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
    for (size_t i = 0; i < k; ++i) {
      const size_t j = i + static_cast<size_t>(rng.UniformInt(idx.size() - i));
      std::swap(idx[i], idx[j]);
    }
    std::vector<uint8_t>& keep = out->keep_scratch;
    keep.assign(refs.size(), 0);
    for (size_t i = 0; i < k; ++i) keep[idx[i]] = 1;
    size_t w = 0;
    for (size_t i = 0; i < refs.size(); ++i) {
      if (keep[i]) refs[w++] = refs[i];
    }
    refs.resize(w);
  }
  const size_t n = refs.size();
  out->points.resize(n);
  out->nocs.resize(n);
  out->rgb.resize(n);
  out->cls.resize(n);
  out->view.resize(n);
  out->view_counts.assign(views.size(), 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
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
  });
  for (size_t i = 0; i < n; ++i) ++out->view_counts[out->view[i]];
}

}  // namespace vrg
