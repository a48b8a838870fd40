// ViewImages' own methods, apart from the Embree renderer that fills them: readers of stored
// images (render_group.h) use them too.
#include <limits>

#include "render/embree_renderer.h"
#include "zarr/zarr_store.h"

namespace vrg {

void ViewImages::Resize(int w, int h, bool half_nocs) {
  // Render overwrites every pixel of every channel, so a same-sized image is reused as is.
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (w == width && h == height && depth.size() == n &&
      (half_nocs ? nocs_half.size() : nocs.size()) == 3 * n) {
    return;
  }
  width = w;
  height = h;
  rgb.assign(3 * n, 0);
  depth.assign(n, 0.f);
  mask.assign(n, kMaskBackground);
  if (half_nocs) {
    nocs_half.assign(3 * n, FloatToHalf(std::numeric_limits<float>::quiet_NaN()));
    ImageBuffer<float>().swap(nocs);
  } else {
    nocs.assign(3 * n, std::numeric_limits<float>::quiet_NaN());
    ImageBuffer<uint16_t>().swap(nocs_half);
  }
}

Vec3f ViewImages::Nocs(size_t pixel) const {
  if (!nocs_half.empty()) {
    const uint16_t* h = &nocs_half[3 * pixel];
    return {HalfToFloat(h[0]), HalfToFloat(h[1]), HalfToFloat(h[2])};
  }
  const float* f = &nocs[3 * pixel];
  return {f[0], f[1], f[2]};
}

}  // namespace vrg
