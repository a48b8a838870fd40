#include <gtest/gtest.h>

#include <cmath>

#include "render/gl/osmesa/osmesa_context.h"
#include "render/image_compare.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/cloth/hand_model.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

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
      const ViewAgreement r = CompareViews(a, b);
      SCOPED_TRACE(std::string(CategoryName(c)) + " " + cam.name);
      EXPECT_GT(r.compared, 5000);
      EXPECT_GE(r.mask(), 0.995);
      EXPECT_GE(r.depth_1mm(), 0.995);
      EXPECT_LE(r.nocs_mean(), 2e-3);
      EXPECT_GE(r.psnr_db(), 30);
      std::printf("%s %s: mask %.5f, depth<=1mm %.5f, NOCS %.2e, PSNR %.1f dB\n", CategoryName(c),
                  cam.name.c_str(), r.mask(), r.depth_1mm(), r.nocs_mean(), r.psnr_db());
    }
  }
}

// What GL cannot draw is refused, never silently left out.
TEST(GlRenderer, RefusesTexturesAndMoreLightsThanItDraws) {
  GarmentOptions go;
  go.category = Category::kTop;
  go.target_vertices = 400;
  const GarmentAsset g = *MakeProceduralGarment(go);
  const ClothSimOptions sim = DefaultClothSimOptions(Category::kTop);
  StatusOr<std::unique_ptr<ViewRenderer>> r = MakeGlViewRenderer(g, sim, RendererOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE((*r)->SetFrame(g.rest_positions, {}).ok());
  Camera cam;
  cam.cam_from_world = LookAt({0, 0, -2}, {0, 0, 0}, {0, 1, 0});
  LightsConfig lights = *LoadLights("default");
  ViewImages out;
  EXPECT_TRUE((*r)->RenderView(cam, lights.lights, lights.materials, &out).ok());
  Materials textured = lights.materials;
  textured.garment_texture = std::make_shared<Texture>();
  const Status t = (*r)->RenderView(cam, lights.lights, textured, &out);
  EXPECT_NE(t.message().find("draws no garment texture"), std::string::npos) << t.message();
  std::vector<Light> many(9);
  for (Light& l : many) l.type = LightType::kDirectional;
  const Status m = (*r)->RenderView(cam, many, lights.materials, &out);
  EXPECT_NE(m.message().find("at most 8"), std::string::npos) << m.message();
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
