#include "render/depth_noise.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace vrg {
namespace {

constexpr double kKinectBaselineFocal = 0.075 * 580;  // m * px
constexpr double kKinectSubpixel = 8;                 // disparity steps per pixel
constexpr double kKinectLateralPx = 0.8;
constexpr double kEdgeFraction = 0.03;  // a neighbour this much of z away makes an edge
constexpr double kEdgeProbability = 0.5;

// Whether pixel (x, y) lies on a depth edge: a 4-neighbour sees nothing or is far in depth.
bool OnEdge(const ImageBuffer<float>& d, int w, int h, int x, int y, float* other) {
  const float z = d[static_cast<size_t>(y) * w + x];
  const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
  bool edge = false;
  for (int i = 0; i < 4; ++i) {
    if (nx[i] < 0 || ny[i] < 0 || nx[i] >= w || ny[i] >= h) continue;
    const float n = d[static_cast<size_t>(ny[i]) * w + nx[i]];
    if (n <= 0 || std::abs(n - z) > kEdgeFraction * z) {
      *other = n;
      edge = true;
      if (n <= 0) return true;  // next to nothing: the strongest kind
    }
  }
  return edge;
}

float Kinect(const ImageBuffer<float>& d, int w, int h, int x, int y, Rng* rng) {
  const int sx =
      std::clamp(x + static_cast<int>(std::lround(kKinectLateralPx * rng->Normal())), 0, w - 1);
  const int sy =
      std::clamp(y + static_cast<int>(std::lround(kKinectLateralPx * rng->Normal())), 0, h - 1);
  const float z = d[static_cast<size_t>(sy) * w + sx];
  if (z < 0.5f || z > 4.5f) return 0;
  float other = 0;
  if (OnEdge(d, w, h, sx, sy, &other) && rng->Bernoulli(kEdgeProbability)) return 0;
  const double noisy = z + DepthNoiseSigmaM(DepthNoise::kKinect, z) * rng->Normal();
  const double disparity =
      std::round(kKinectSubpixel * kKinectBaselineFocal / noisy) / kKinectSubpixel;
  return disparity > 0 ? static_cast<float>(kKinectBaselineFocal / disparity) : 0.f;
}

float L515(const ImageBuffer<float>& d, int w, int h, int x, int y, Rng* rng) {
  double z = d[static_cast<size_t>(y) * w + x];
  if (z < 0.25 || z > 9) return 0;
  float other = 0;
  if (OnEdge(d, w, h, x, y, &other) && rng->Bernoulli(kEdgeProbability)) {
    if (other <= 0) return 0;
    z += rng->Uniform(0, 1) * (other - z);  // a mixed pixel between the two surfaces
  }
  const double noisy = z + DepthNoiseSigmaM(DepthNoise::kL515, z) * rng->Normal();
  return static_cast<float>(std::round(noisy / 0.00025) * 0.00025);
}

}  // namespace

const char* DepthNoiseName(DepthNoise m) {
  switch (m) {
    case DepthNoise::kKinect:
      return "kinect";
    case DepthNoise::kL515:
      return "l515";
    case DepthNoise::kNone:
      break;
  }
  return "none";
}

std::optional<DepthNoise> ParseDepthNoise(const std::string& name) {
  for (DepthNoise m : {DepthNoise::kNone, DepthNoise::kKinect, DepthNoise::kL515})
    if (name == DepthNoiseName(m)) return m;
  return std::nullopt;
}

double DepthNoiseSigmaM(DepthNoise m, double z) {
  switch (m) {
    case DepthNoise::kKinect:
      return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    case DepthNoise::kL515:
      return 0.0015 + 0.0010 * z;
    case DepthNoise::kNone:
      break;
  }
  return 0;
}

void ApplyDepthNoise(const DepthNoiseOptions& o, const ViewImages& view, uint64_t key,
                     ImageBuffer<float>* noisy) {
  const int w = view.width, h = view.height;
  noisy->resize(static_cast<size_t>(w) * h);
  Rng rng = Rng(o.seed).Fork(key);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      float& out = (*noisy)[i];
      if (view.depth[i] <= 0 || o.model == DepthNoise::kNone) {
        out = o.model == DepthNoise::kNone ? view.depth[i] : 0.f;
        continue;
      }
      out = o.model == DepthNoise::kKinect ? Kinect(view.depth, w, h, x, y, &rng)
                                           : L515(view.depth, w, h, x, y, &rng);
    }
  }
}

}  // namespace vrg
