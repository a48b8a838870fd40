#include "render/depth_noise.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/render_config.h"

namespace vrg {
namespace {

// A view of `w` x `h` whose depth is `left` for x < split and `right` beyond.
ViewImages Step(int w, int h, int split, float left, float right) {
  ViewImages v;
  v.Resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v.depth[static_cast<size_t>(y) * w + x] = x < split ? left : right;
  return v;
}

struct Moments {
  double mean = 0, sd = 0;
  int64_t zeros = 0;
};

Moments Measure(const ImageBuffer<float>& d) {
  Moments m;
  int64_t n = 0;
  double s = 0, s2 = 0;
  for (float z : d) {
    if (z <= 0) {
      ++m.zeros;
      continue;
    }
    s += z, s2 += double(z) * z, ++n;
  }
  m.mean = s / n;
  m.sd = std::sqrt(s2 / n - m.mean * m.mean);
  return m;
}

// On a plane 2 m away: the mean stays, the spread is the model's axial noise (plus the Kinect's
// disparity quantisation, 11.5 mm steps at 2 m), values lie on each sensor's grid.
TEST(DepthNoise, PlaneStatisticsAndQuantisation) {
  const ViewImages plane = Step(200, 200, 200, 2.0f, 2.0f);
  for (DepthNoise model : {DepthNoise::kKinect, DepthNoise::kL515}) {
    ImageBuffer<float> noisy;
    ApplyDepthNoise({model, 7}, plane, 1, &noisy);
    const Moments m = Measure(noisy);
    const double sigma = DepthNoiseSigmaM(model, 2.0);
    const double step = model == DepthNoise::kKinect ? 4.0 / (0.075 * 580 * 8) : 0.00025;
    const double expected = std::sqrt(sigma * sigma + step * step / 12);
    EXPECT_EQ(m.zeros, 0) << DepthNoiseName(model);
    EXPECT_NEAR(m.mean, 2.0, 0.002) << DepthNoiseName(model);
    EXPECT_NEAR(m.sd, expected, 0.1 * expected) << DepthNoiseName(model);
    for (size_t i = 0; i < noisy.size(); i += 97) {
      const double units =
          model == DepthNoise::kKinect ? 0.075 * 580 * 8 / noisy[i] : noisy[i] / 0.00025;
      EXPECT_NEAR(units, std::round(units), 1e-3) << DepthNoiseName(model) << " " << noisy[i];
    }
  }
  EXPECT_NEAR(DepthNoiseSigmaM(DepthNoise::kL515, 1.0), 0.0025, 1e-12);  // the datasheet's
}

// Edges drop (next to nothing) or mix (between two surfaces); far from them nothing drops; the
// same key draws the same noise, another key other noise.
TEST(DepthNoise, EdgesDropOrMixAndTheKeyDecides) {
  const ViewImages cliff = Step(100, 400, 50, 1.5f, 0.f);
  for (DepthNoise model : {DepthNoise::kKinect, DepthNoise::kL515}) {
    ImageBuffer<float> noisy;
    ApplyDepthNoise({model, 3}, cliff, 9, &noisy);
    int64_t edge_zeros = 0, inner_zeros = 0, beyond = 0;
    for (int y = 0; y < 400; ++y) {
      edge_zeros += noisy[y * 100 + 49] == 0;
      for (int x = 0; x < 45; ++x) inner_zeros += noisy[y * 100 + x] == 0;
      for (int x = 50; x < 100; ++x) beyond += noisy[y * 100 + x] != 0;
    }
    EXPECT_GT(edge_zeros, 120) << DepthNoiseName(model);  // about half of 400
    EXPECT_LT(edge_zeros, 320) << DepthNoiseName(model);
    EXPECT_EQ(inner_zeros, 0) << DepthNoiseName(model);
    EXPECT_EQ(beyond, 0) << DepthNoiseName(model);  // no return where the scene has nothing
    ImageBuffer<float> again, other;
    ApplyDepthNoise({model, 3}, cliff, 9, &again);
    ApplyDepthNoise({model, 3}, cliff, 10, &other);
    EXPECT_EQ(noisy, again);
    EXPECT_NE(noisy, other);
  }
  const ViewImages step = Step(100, 400, 50, 1.5f, 2.0f);
  ImageBuffer<float> noisy;
  ApplyDepthNoise({DepthNoise::kL515, 3}, step, 9, &noisy);
  int64_t mixed = 0;
  for (int y = 0; y < 400; ++y)
    for (int x : {49, 50}) mixed += noisy[y * 100 + x] > 1.55f && noisy[y * 100 + x] < 1.95f;
  EXPECT_GT(mixed, 150);  // of 800 edge pixels, half mix, most of those clearly between
}

TEST(MaterialRandomisation, ColoursJitterPerVideoWithinTheirRange) {
  LightsConfig c = *LoadLights("default");
  c.garment_color_jitter = 0.2;
  c.table_color_jitter = 0.1;
  const Materials a = ResolveMaterials(c, 1), b = ResolveMaterials(c, 2),
                  a2 = ResolveMaterials(c, 1);
  EXPECT_EQ(a.garment_front.x, a2.garment_front.x);
  EXPECT_NE(a.garment_front.x, b.garment_front.x);
  for (const Materials* m : {&a, &b}) {
    EXPECT_LE(std::abs(m->garment_back.y - c.materials.garment_back.y), 0.2 + 1e-12);
    EXPECT_LE(std::abs(m->table.z - c.materials.table.z), 0.1 + 1e-12);
  }
  const nlohmann::json drawn = DrawnJson(ResolveLights(c, 1), a);
  EXPECT_EQ(drawn["materials"]["garment_front"][0].get<double>(), a.garment_front.x);
  EXPECT_EQ(drawn["lights"].size(), 3u);
  EXPECT_TRUE(drawn["materials"]["garment_texture"].is_null());
}

}  // namespace
}  // namespace vrg
