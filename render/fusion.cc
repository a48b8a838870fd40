#include "render/fusion.h"

#include <emmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/random.h"

namespace vrg {
namespace {

// The depth a view's points come from: a sensor's when it has one, else the exact one.
const ImageBuffer<float>& SensorDepth(const ViewImages& v) {
  return v.depth_noisy.empty() ? v.depth : v.depth_noisy;
}

// The mask labels a cloud keeps, compared 16 pixels at a time (SSE2).
struct KeptLabels {
  uint8_t table[256] = {};
  __m128i labels[4];
  int count = 0;

  explicit KeptLabels(const FusionOptions& o) {
    auto keep = [&](uint8_t label) {
      table[label] = 1;
      labels[count++] = _mm_set1_epi8(static_cast<char>(label));
    };
    keep(kMaskGarment);
    if (o.include_table) keep(kMaskTable);
    if (o.include_hands) keep(kMaskLeftHand), keep(kMaskRightHand);
  }
  // Bit i set: pixel i of the 16 at p is kept.
  int Bits(const uint8_t* p) const {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    __m128i m = _mm_cmpeq_epi8(v, labels[0]);
    for (int k = 1; k < count; ++k) m = _mm_or_si128(m, _mm_cmpeq_epi8(v, labels[k]));
    return _mm_movemask_epi8(m);
  }
};

// The candidates: each view's count (in parallel), then each view's pixel indices written at its
// offset (in parallel), so that they are in view, then pixel order.
void FindCandidates(const std::vector<ViewImages>& views, const FusionOptions& o, FusedCloud* out) {
  const size_t V = views.size();
  const KeptLabels keep(o);
  std::vector<int64_t>& offsets = out->view_offsets;
  offsets.assign(V + 1, 0);
  tbb::parallel_for(size_t{0}, V, [&](size_t v) {
    const ImageBuffer<uint8_t>& mask = views[v].mask;
    const size_t n = mask.size();
    int64_t count = 0;
    size_t px = 0;
    for (; px + 16 <= n; px += 16) count += __builtin_popcount(keep.Bits(&mask[px]));
    for (; px < n; ++px) count += keep.table[mask[px]];
    offsets[v + 1] = count;
  });
  for (size_t v = 0; v < V; ++v) offsets[v + 1] += offsets[v];
  const size_t candidates = static_cast<size_t>(offsets[V]);
  out->candidates = static_cast<int64_t>(candidates);
  std::vector<uint32_t>& pixels = out->candidate_pixels;
  pixels.resize(candidates);
  tbb::parallel_for(size_t{0}, V, [&](size_t v) {
    const ImageBuffer<uint8_t>& mask = views[v].mask;
    const size_t n = mask.size();
    uint32_t* w = pixels.data() + offsets[v];
    size_t px = 0;
    for (; px + 16 <= n; px += 16) {
      for (int bits = keep.Bits(&mask[px]); bits; bits &= bits - 1)
        *w++ = static_cast<uint32_t>(px + static_cast<size_t>(__builtin_ctz(bits)));
    }
    for (; px < n; ++px) {
      if (keep.table[mask[px]]) *w++ = static_cast<uint32_t>(px);
    }
  });
}

// The kept candidates, ascending: all of them, or a uniform subset of max_points.
void KeepCandidates(const FusionOptions& o, uint64_t frame_key, FusedCloud* out) {
  const size_t candidates = out->candidate_pixels.size();
  std::vector<uint32_t>& kept = out->kept;
  if (o.max_points > 0 && candidates > static_cast<size_t>(o.max_points)) {
    // A uniform subset of k candidates: indices drawn with the pinned RNG into a bit set, repeats
    // drawn again (when k > n / 2, the n - k dropped ones are drawn instead, so that at most half
    // the draws repeat), then read out in view/pixel order. The set is 1 bit per candidate, so it
    // stays in cache where a permutation of the candidates would not.
    Rng rng = Rng(o.seed).Fork(frame_key);
    const size_t k = static_cast<size_t>(o.max_points);
    const bool draw_dropped = k > candidates / 2;
    const size_t draws = draw_dropped ? candidates - k : k;
    std::vector<uint64_t>& bits = out->drawn;
    bits.assign((candidates + 63) / 64, 0);
    for (size_t got = 0; got < draws;) {
      const uint64_t j = rng.UniformInt(candidates);
      uint64_t& word = bits[j >> 6];
      const uint64_t bit = uint64_t{1} << (j & 63);
      got += (word & bit) == 0;
      word |= bit;
    }
    kept.clear();
    kept.reserve(k);
    for (size_t w = 0; w < bits.size(); ++w) {
      uint64_t x = draw_dropped ? ~bits[w] : bits[w];
      if (draw_dropped && w + 1 == bits.size() && candidates % 64)
        x &= (uint64_t{1} << (candidates % 64)) - 1;
      for (; x; x &= x - 1)
        kept.push_back(static_cast<uint32_t>(64 * w + static_cast<size_t>(__builtin_ctzll(x))));
    }
  } else {
    kept.resize(candidates);
    for (size_t i = 0; i < candidates; ++i) kept[i] = static_cast<uint32_t>(i);
  }
}

// The kept pixels' points, NOCS, colours, classes and views.
void WritePoints(const std::vector<Camera>& cameras, const std::vector<ViewImages>& views,
                 FusedCloud* out) {
  const size_t V = views.size();
  const std::vector<int64_t>& offsets = out->view_offsets;
  const std::vector<uint32_t>& pixels = out->candidate_pixels;
  const std::vector<uint32_t>& kept = out->kept;
  const size_t n = kept.size();
  out->points.resize(n);
  out->nocs.resize(n);
  out->rgb.resize(n);
  out->cls.resize(n);
  out->view.resize(n);
  out->view_counts.assign(V, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Per view: the camera centre and the rotation to the world, and where its kept points end.
  struct ViewFrame {
    Vec3d center;
    Quatd world_from_cam;
    size_t end;
  };
  std::vector<ViewFrame> frames(V);
  for (size_t v = 0, first = 0; v < V; ++v) {
    const size_t end = static_cast<size_t>(
        std::lower_bound(kept.begin() + first, kept.end(), static_cast<uint32_t>(offsets[v + 1])) -
        kept.begin());
    out->view_counts[v] = static_cast<int32_t>(end - first);
    frames[v] = {cameras[v].CenterInWorld(), cameras[v].cam_from_world.rotation.Conjugate(), end};
    first = end;
  }
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
        size_t v = 0;
        while (frames[v].end <= r.begin()) ++v;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          while (frames[v].end <= i) ++v;
          const ViewImages& img = views[v];
          const Camera& cam = cameras[v];
          const uint32_t px = pixels[kept[i]];
          if (i + 16 < r.end()) {
            // The kept pixels are sparse in the view buffers: fetch ahead (same view or the next).
            const size_t ahead = i + 16;
            const size_t va = frames[v].end <= ahead ? std::min(v + 1, V - 1) : v;
            const uint32_t pa = pixels[kept[ahead]];
            __builtin_prefetch(&SensorDepth(views[va])[pa]);
            __builtin_prefetch(views[va].nocs_half.empty()
                                   ? static_cast<const void*>(&views[va].nocs[3 * pa])
                                   : &views[va].nocs_half[3 * pa]);
            __builtin_prefetch(&views[va].rgb[3 * pa]);
            __builtin_prefetch(&views[va].mask[pa]);
          }
          const int u = static_cast<int>(px % static_cast<uint32_t>(img.width));
          const int row = static_cast<int>(px / static_cast<uint32_t>(img.width));
          // As Camera::RayDirection, with the rotation hoisted.
          const Vec3d d = frames[v].world_from_cam.Rotate(
              {(u - cam.cx) / cam.fx, (row - cam.cy) / cam.fy, 1.0});
          out->points[i] =
              ToFloat(frames[v].center + d * static_cast<double>(SensorDepth(img)[px]));
          const uint8_t m = img.mask[px];
          const bool garment = m == kMaskGarment;
          out->cls[i] = garment ? static_cast<uint8_t>(kPointGarment) : m;
          out->nocs[i] = garment ? img.Nocs(px) : Vec3f(nan, nan, nan);
          out->rgb[i] = {img.rgb[3 * px], img.rgb[3 * px + 1], img.rgb[3 * px + 2]};
          out->view[i] = static_cast<uint8_t>(v);
        }
      });
}

// A sensor's depth has holes where the scene has surfaces: such pixels are no candidates.
void DropPixelsWithoutReturn(const std::vector<ViewImages>& views, FusedCloud* out) {
  std::vector<uint32_t>& pixels = out->candidate_pixels;
  std::vector<int64_t>& offsets = out->view_offsets;
  size_t w = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    const size_t begin = static_cast<size_t>(offsets[v]), end = static_cast<size_t>(offsets[v + 1]);
    offsets[v] = static_cast<int64_t>(w);
    const ImageBuffer<float>& depth = SensorDepth(views[v]);
    for (size_t i = begin; i < end; ++i)
      if (depth[pixels[i]] > 0) pixels[w++] = pixels[i];
  }
  offsets[views.size()] = static_cast<int64_t>(w);
  pixels.resize(w);
  out->candidates = static_cast<int64_t>(w);
}

}  // namespace

void FusePointCloud(const std::vector<Camera>& cameras, const std::vector<ViewImages>& views,
                    const FusionOptions& o, uint64_t frame_key, FusedCloud* out) {
  FindCandidates(views, o, out);
  bool sensor = false;
  for (const ViewImages& v : views) sensor |= !v.depth_noisy.empty();
  if (sensor) DropPixelsWithoutReturn(views, out);
  KeepCandidates(o, frame_key, out);
  WritePoints(cameras, views, out);
}

}  // namespace vrg
