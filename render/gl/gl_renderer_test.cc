#include "render/gl/gl_renderer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/cloth/cloth_sim.h"
#include "sim/cloth/hand_model.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

struct Agreement {
  double mask = 0;       // share of pixels with the same label
  double depth_1mm = 0;  // of eroded garment pixels both see: share within 1 mm
  double nocs_mean = 0;  // mean |NOCS difference| over those pixels (per channel)
  double psnr_db = 0;    // RGB, all pixels
  int64_t compared = 0;  // eroded garment pixels
};

// Garment pixels whose 8 neighbours are garment in both images: away from the silhouette.
Agreement Compare(const ViewImages& a, const ViewImages& b) {
  Agreement r;
  const int w = a.width, h = a.height;
  const size_t n = static_cast<size_t>(w) * h;
  int64_t same = 0, within = 0;
  double nocs = 0, sq = 0;
  for (size_t i = 0; i < n; ++i) {
    same += a.mask[i] == b.mask[i];
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgb[3 * i + c]) - b.rgb[3 * i + c];
      sq += d * d;
    }
  }
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      bool inner = true;
      for (int dy = -1; dy <= 1 && inner; ++dy)
        for (int dx = -1; dx <= 1 && inner; ++dx) {
          const size_t j = static_cast<size_t>(y + dy) * w + x + dx;
          inner = a.mask[j] == kMaskGarment && b.mask[j] == kMaskGarment;
        }
      if (!inner) continue;
      const size_t i = static_cast<size_t>(y) * w + x;
      ++r.compared;
      within += std::abs(a.depth[i] - b.depth[i]) <= 0.001f;
      const Vec3f na = a.Nocs(i), nb = b.Nocs(i);
      nocs += (std::abs(na.x - nb.x) + std::abs(na.y - nb.y) + std::abs(na.z - nb.z)) / 3;
    }
  }
  r.mask = double(same) / n;
  r.depth_1mm = r.compared ? double(within) / r.compared : 0;
  r.nocs_mean = r.compared ? nocs / r.compared : 0;
  const double mse = sq / (3.0 * n);
  r.psnr_db = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99;
  return r;
}

// The same garment, table, hands, lights and cameras through both backends: the labels agree
// (the cross-check thresholds of docs/RENDERING.md) and the colours nearly so.
TEST(GlRenderer, AgreesWithEmbreeOnEveryCategory) {
  StatusOr<std::unique_ptr<GlContext>> probe = CreateOsMesaContext();
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();
  probe->reset();
  const LightsConfig lights = *LoadLights("default");
  const RigConfig rig = *LoadRig("vrfolding");
  for (Category c : AllCategories()) {
    GarmentOptions go;
    go.category = c;
    const GarmentAsset g = *MakeProceduralGarment(go);
    const ClothSimOptions sim = DefaultClothSimOptions(c);
    const SimModel model = *CompileSimModel(g, sim);
    const Rigid3d place = FlatOnTable(model, 0.01);
    std::vector<Vec3f> world;
    for (const Vec3f& p : g.rest_positions) {
      Vec3d x = place * ToDouble(p);
      x.y += 0.05 * std::sin(6 * x.x) * std::cos(5 * x.z);  // folds, so that layers overlap
      world.push_back(ToFloat(x));
    }
    std::array<HandInput, 2> hands;
    for (int s = 0; s < 2; ++s) {
      Rigid3d wrist;
      wrist.translation = {s == 0 ? -0.2 : 0.2, sim.table_top_m + 0.12, 0.0};
      hands[s] = MakeScriptedHand(static_cast<HandSide>(s), wrist, 0.03, 0);
    }
    RendererOptions ro;
    ro.shadows = false;
    auto embree = EmbreeRenderer::Create(g, sim, ro);
    ASSERT_TRUE(embree.ok());
    StatusOr<std::unique_ptr<GlContext>> context = CreateOsMesaContext();
    ASSERT_TRUE(context.ok());
    auto gl = GlRenderer::Create(std::move(*context), g, sim, ro);
    ASSERT_TRUE(gl.ok()) << gl.status().ToString();
    ASSERT_TRUE((*embree)->SetFrame(world, hands).ok());
    ASSERT_TRUE((*gl)->SetFrame(world, hands).ok());
    Box3d box;
    for (const Vec3f& p : world) box.Extend(ToDouble(p));
    for (const Camera& cam : ResolveCameras(rig, 11 + static_cast<int>(c), box.Center())) {
      ViewImages a, b;
      (*embree)->Render(cam, ResolveLights(lights, 0), lights.materials, &a);
      ASSERT_TRUE((*gl)->Render(cam, ResolveLights(lights, 0), lights.materials, &b).ok());
      const Agreement r = Compare(a, b);
      SCOPED_TRACE(std::string(CategoryName(c)) + " " + cam.name);
      EXPECT_GT(r.compared, 5000);
      EXPECT_GE(r.mask, 0.995);
      EXPECT_GE(r.depth_1mm, 0.995);
      EXPECT_LE(r.nocs_mean, 2e-3);
      EXPECT_GE(r.psnr_db, 30);
      std::printf("%s %s: mask %.5f, depth<=1mm %.5f, NOCS %.2e, PSNR %.1f dB\n", CategoryName(c),
                  cam.name.c_str(), r.mask, r.depth_1mm, r.nocs_mean, r.psnr_db);
    }
  }
}

TEST(GlRenderer, ProjectionPutsPointsOnOpenCvPixelCentres) {
  Camera c;
  c.width = 640, c.height = 480, c.fx = 500, c.fy = 520, c.cx = 319.5, c.cy = 239.5;
  const std::array<float, 16> p = ClipFromView(c);
  // A point at OpenCV (u, v) = (100, 50), z = 2: GL camera (x, -y, -z).
  const double z = 2, x = (100 - c.cx) / c.fx * z, y = (50 - c.cy) / c.fy * z;
  const double gx = x, gy = -y, gz = -z;
  const double cx = p[0] * gx + p[8] * gz, cy = p[5] * gy + p[9] * gz, cw = -gz;
  const double xw = (cx / cw + 1) / 2 * c.width, yw = (cy / cw + 1) / 2 * c.height;
  EXPECT_NEAR(xw, 100 + 0.5, 1e-4);
  EXPECT_NEAR(yw, c.height - (50 + 0.5), 1e-4);
}

}  // namespace
}  // namespace vrg
