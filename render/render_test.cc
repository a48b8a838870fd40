#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <vector>

#include "image/png.h"
#include "render/camera.h"
#include "render/embree_renderer.h"
#include "render/pixel_rows.h"
#include "render/render_config.h"
#include "sim/cloth/hand_model.h"
#include "sim/garment/garment_generator.h"
#include "zarr/zarr_store.h"

namespace vrg {
namespace {

// A deliberately asymmetric camera (fx != fy, off-centre principal point) to catch half-pixel,
// transpose and flip bugs.
Camera TestCamera(const Vec3d& eye, const Vec3d& target) {
  Camera c;
  c.fx = 610;
  c.fy = 590;
  c.cx = 317.3;
  c.cy = 243.8;
  c.width = 640;
  c.height = 480;
  c.cam_from_world = LookAt(eye, target, {0, 1, 0});
  return c;
}

// NOCS as an affine function of the position, so barycentric interpolation is exact.
Vec3d AffineNocs(const Vec3d& p) { return {0.5 + 0.2 * p.x, 0.5 + 0.1 * p.y, 0.5 + 0.15 * p.z}; }

// A flat quad garment (2 triangles).
GarmentAsset Quad(const std::array<Vec3d, 4>& corners) {
  GarmentAsset g;
  for (const Vec3d& p : corners) {
    g.rest_positions.push_back(ToFloat(p));
    g.nocs.push_back(ToFloat(AffineNocs(p)));
    g.vertex_panel.push_back(Panel::kFront);
  }
  g.faces = {{0, 1, 2}, {0, 2, 3}};
  return g;
}

RendererOptions NoTable() {
  RendererOptions o;
  o.table = false;
  return o;
}

// The default procedural Tshirt (seed 0, 2,000 vertices: seams, thousands of triangles) lying
// 2 cm above the table, its height waved by `wave_m` * sin(6 x), and both hands 15 cm above it.
struct GarmentScene {
  GarmentAsset garment;
  ClothSimOptions sim;
  std::vector<Vec3f> world;
  std::array<HandInput, 2> hands;
};
GarmentScene GarmentOnTable(double wave_m) {
  GarmentScene s;
  s.garment = *MakeProceduralGarment(GarmentOptions{});
  s.sim = DefaultClothSimOptions(s.garment.category);
  s.world = s.garment.rest_positions;
  for (Vec3f& p : s.world)
    p.y += static_cast<float>(s.sim.table_top_m + 0.02 + wave_m * std::sin(6 * p.x));
  for (int side = 0; side < 2; ++side) {
    Rigid3d wrist;
    wrist.translation = {side == 0 ? -0.2 : 0.2, s.sim.table_top_m + 0.15, 0.0};
    s.hands[side] = MakeScriptedHand(static_cast<HandSide>(side), wrist, 0.03, 0);
  }
  return s;
}

TEST(Camera, OpenCvPixelConvention) {
  const Camera c = TestCamera({0.3, 1.5, 1.2}, {0, 0.6, 0});
  // The look-at target lands on the principal point; image y points down (world up = -v).
  const Vec3d t = c.Project({0, 0.6, 0});
  EXPECT_NEAR(t.x, c.cx, 1e-9);
  EXPECT_NEAR(t.y, c.cy, 1e-9);
  EXPECT_LT(c.Project({0, 0.7, 0}).y, c.cy);
  // Round trip: a point's pixel, back-projected along RayDirection by its depth, is the point.
  const Vec3d p(0.12, 0.55, -0.2);
  const Vec3d uvz = c.Project(p);
  const Vec3d back = c.CenterInWorld() + c.RayDirection(uvz.x, uvz.y) * uvz.z;
  EXPECT_NEAR(Norm(back - p), 0, 1e-12);
  // Rotation matrix round trip.
  double m[9];
  RotationToMatrix(c.cam_from_world.rotation, m);
  const Quatd q = MatrixToRotation(m);
  EXPECT_NEAR(Norm(q.Rotate({0.3, -0.2, 0.9}) - c.cam_from_world.rotation.Rotate({0.3, -0.2, 0.9})),
              0, 1e-12);
}

TEST(EmbreeRenderer, FrontoParallelPlaneDepthMaskNocs) {
  // Camera at the origin looking down -y... use a camera looking along +z at a plane z = 2.
  Camera c = TestCamera({0, 0, 0}, {0, 0, 1});
  const double z0 = 2.0;
  const GarmentAsset g =
      Quad({Vec3d(-5, -5, z0), Vec3d(5, -5, z0), Vec3d(5, 5, z0), Vec3d(-5, 5, z0)});
  auto r = EmbreeRenderer::Create(g, DefaultClothSimOptions(Category::kTop), NoTable());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE((*r)->SetFrame(g.rest_positions, {}).ok());
  ViewImages img;
  (*r)->Render(c, ResolveLights(*LoadLights("default"), 0), Materials{}, &img);
  double max_rel = 0, max_nocs = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const size_t px = static_cast<size_t>(v) * c.width + u;
      ASSERT_EQ(img.mask[px], kMaskGarment);
      max_rel = std::max(max_rel, std::abs(img.depth[px] - z0) / z0);
      const Vec3d p = c.CenterInWorld() + c.RayDirection(u, v) * z0;
      const Vec3d n = AffineNocs(p);
      max_nocs =
          std::max({max_nocs, std::abs(img.nocs[3 * px] - n.x),
                    std::abs(img.nocs[3 * px + 1] - n.y), std::abs(img.nocs[3 * px + 2] - n.z)});
    }
  }
  EXPECT_LT(max_rel, 1e-6);
  EXPECT_LT(max_nocs, 1e-5);
}

TEST(EmbreeRenderer, SlantedPlaneAndSphereMatchClosedForms) {
  const Camera c = TestCamera({0.4, 1.3, 1.5}, {0, 0.5, 0});
  // A slanted plane through (0, 0.5, 0) with normal nrm, as a big quad.
  const Vec3d nrm = Normalized(Vec3d(0.2, 1, 0.3));
  const Vec3d t1 = Normalized(Cross(nrm, Vec3d(1, 0, 0))), t2 = Cross(nrm, t1);
  const Vec3d o(0, 0.5, 0);
  const GarmentAsset g =
      Quad({o - t1 * 3 - t2 * 3, o + t1 * 3 - t2 * 3, o + t1 * 3 + t2 * 3, o - t1 * 3 + t2 * 3});
  auto r = EmbreeRenderer::Create(g, DefaultClothSimOptions(Category::kTop), NoTable());
  ASSERT_TRUE(r.ok());
  // A sphere: the right hand with every joint at one point.
  const Vec3d sc(0.05, 0.62, 0.1);
  const double radius = 0.05;
  std::array<HandInput, 2> hands{};
  hands[1].active = true;
  for (HandJointPose& j : hands[1].joints) {
    j.world_from_joint.translation = sc;
    j.radius_m = radius;
    j.position_valid = true;
  }
  ASSERT_TRUE((*r)->SetFrame(g.rest_positions, hands).ok());
  ViewImages img;
  (*r)->Render(c, {}, Materials{}, &img);
  const Vec3d e = c.CenterInWorld();
  double plane_err = 0, sphere_err = 0;
  int sphere_px = 0, mismatched = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const size_t px = static_cast<size_t>(v) * c.width + u;
      const Vec3d d = c.RayDirection(u, v);  // z-scaled: t = z-depth
      // Ray-sphere (nearest root) in units of d.
      const Vec3d oc = e - sc;
      const double a = Dot(d, d), b = 2 * Dot(oc, d), cc = Dot(oc, oc) - radius * radius;
      const double disc = b * b - 4 * a * cc;
      const double ts = disc >= 0 ? (-b - std::sqrt(disc)) / (2 * a) : INFINITY;
      const double tp = Dot(o - e, nrm) / Dot(d, nrm);
      const bool expect_sphere = ts < tp;
      // Pixels within a hair of the silhouette may go either way.
      if (disc >= 0 && std::abs(disc) < 1e-4 * b * b) continue;
      if (expect_sphere) {
        ++sphere_px;
        if (img.mask[px] != kMaskRightHand) {
          ++mismatched;
          continue;
        }
        sphere_err = std::max(sphere_err, std::abs(img.depth[px] - ts));
      } else {
        if (img.mask[px] != kMaskGarment) {
          ++mismatched;
          continue;
        }
        plane_err = std::max(plane_err, std::abs(img.depth[px] - tp));
      }
    }
  }
  EXPECT_GT(sphere_px, 500);
  EXPECT_LE(mismatched, 2);
  EXPECT_LT(plane_err, 1e-4);
  EXPECT_LT(sphere_err, 1e-4);
}

TEST(EmbreeRenderer, MasksPartitionPixelsAndLabelsAgree) {
  // A garment quad lying on the table, seen from above at an angle; the table around it.
  const ClothSimOptions sim = DefaultClothSimOptions(Category::kTop);
  const float y = static_cast<float>(sim.table_top_m + 0.01);
  const GarmentAsset g =
      Quad({Vec3d(-0.3, y, -0.3), Vec3d(0.3, y, -0.3), Vec3d(0.3, y, 0.3), Vec3d(-0.3, y, 0.3)});
  auto r = EmbreeRenderer::Create(g, sim, RendererOptions{});
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE((*r)->SetFrame(g.rest_positions, {}).ok());
  const Camera c = TestCamera({0.5, 1.8, 1.2}, {0, sim.table_top_m, 0});
  ViewImages img;
  (*r)->Render(c, ResolveLights(*LoadLights("default"), 0), Materials{}, &img);
  int counts[5] = {};
  for (size_t px = 0; px < img.mask.size(); ++px) {
    ASSERT_LE(img.mask[px], 4);
    ++counts[img.mask[px]];
    EXPECT_EQ(img.depth[px] > 0, img.mask[px] != kMaskBackground);
    const bool nocs_valid = std::isfinite(img.nocs[3 * px]);
    EXPECT_EQ(nocs_valid, img.mask[px] == kMaskGarment);
    if (nocs_valid) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(img.nocs[3 * px + k], 0.f);
        EXPECT_LE(img.nocs[3 * px + k], 1.f);
      }
    }
  }
  EXPECT_GT(counts[kMaskGarment], 1000);
  EXPECT_GT(counts[kMaskTable], 1000);
  EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3] + counts[4], c.width * c.height);
  // The garment's centre projects onto a garment pixel.
  const Vec3d centre = c.Project({0, y, 0});
  EXPECT_EQ(img.mask[static_cast<size_t>(std::lround(centre.y)) * c.width + std::lround(centre.x)],
            kMaskGarment);
  // A lit garment pixel is green (front colour), a table pixel is grey-ish.
  const size_t gp = static_cast<size_t>(std::lround(centre.y)) * c.width + std::lround(centre.x);
  EXPECT_GT(img.rgb[3 * gp + 1], img.rgb[3 * gp + 0]);
  EXPECT_GT(img.rgb[3 * gp + 1], img.rgb[3 * gp + 2]);
}

TEST(EmbreeRenderer, SameBytesForAnyThreadCount) {
  const ClothSimOptions sim = DefaultClothSimOptions(Category::kTop);
  const float y = static_cast<float>(sim.table_top_m + 0.02);
  GarmentAsset g = Quad({Vec3d(-0.3, y, -0.3), Vec3d(0.3, y + 0.1f, -0.3), Vec3d(0.3, y, 0.3),
                         Vec3d(-0.3, y + 0.05f, 0.3)});
  const Camera c = TestCamera({0.7, 1.6, 1.0}, {0, sim.table_top_m, 0});
  std::vector<ViewImages> out(2);
  for (int threads : {1, 2}) {
    RendererOptions o;
    o.threads = threads;
    auto r = EmbreeRenderer::Create(g, sim, o);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE((*r)->SetFrame(g.rest_positions, {}).ok());
    std::vector<Light> lights = ResolveLights(*LoadLights("default"), 0);
    lights[1].cast_shadows = true;
    (*r)->Render(c, lights, Materials{}, &out[threads - 1]);
  }
  EXPECT_EQ(out[0].rgb, out[1].rgb);
  EXPECT_EQ(out[0].mask, out[1].mask);
  EXPECT_EQ(0, std::memcmp(out[0].depth.data(), out[1].depth.data(), out[0].depth.size() * 4));
  EXPECT_EQ(0, std::memcmp(out[0].nocs.data(), out[1].nocs.data(), out[0].nocs.size() * 4));
}

TEST(EmbreeRenderer, HalfNocsIsTheFloatNocsRoundedToHalf) {
  const GarmentScene scene = GarmentOnTable(0);
  const Camera c = TestCamera({0.7, 1.6, 1.0}, {0, scene.sim.table_top_m, 0});
  const std::vector<Light> lights = ResolveLights(*LoadLights("default"), 0);
  ViewImages full, half;
  for (bool use_half : {false, true}) {
    RendererOptions o;
    o.half_nocs = use_half;
    auto r = EmbreeRenderer::Create(scene.garment, scene.sim, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_TRUE((*r)->SetFrame(scene.world, scene.hands).ok());
    (*r)->Render(c, lights, Materials{}, use_half ? &half : &full);
  }
  EXPECT_TRUE(half.nocs.empty());
  EXPECT_TRUE(full.nocs_half.empty());
  EXPECT_EQ(full.rgb, half.rgb);
  EXPECT_EQ(full.mask, half.mask);
  EXPECT_EQ(full.depth, half.depth);
  ImageBuffer<uint16_t> rounded(full.nocs.size());
  FloatsToHalves(full.nocs.data(), full.nocs.size(), rounded.data());
  EXPECT_EQ(rounded, half.nocs_half);
  int garment_pixels = 0, hand_pixels = 0;
  for (size_t px = 0; px < full.mask.size(); ++px) {
    garment_pixels += full.mask[px] == kMaskGarment;
    hand_pixels += full.mask[px] == kMaskLeftHand || full.mask[px] == kMaskRightHand;
    const Vec3f f = full.Nocs(px), h = half.Nocs(px);
    if (full.mask[px] != kMaskGarment) {
      EXPECT_TRUE(std::isnan(f.x) && std::isnan(h.x) && std::isnan(h.y) && std::isnan(h.z));
      continue;
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(h[k], f[k], 1e-3f);  // half: 11-bit mantissa
  }
  EXPECT_GT(garment_pixels, 10000);
  EXPECT_GT(hand_pixels, 50);
}

TEST(EmbreeRenderer, FlatColouredTrianglesMatchPerPixelShading) {
  // With ambient and directional lights only, rows on triangles of one colour take it from a
  // table computed per view; a point light of zero intensity forces per-pixel shading of the
  // same scene. The two must agree up to the rounding of the normal (one sRGB level).
  const GarmentScene scene = GarmentOnTable(0.05);
  const std::vector<Light> lights = ResolveLights(*LoadLights("default"), 0);
  std::vector<Light> per_pixel = lights;
  Light dark;
  dark.type = LightType::kPoint;
  dark.position = {0, 2, 0};
  dark.intensity = 0;
  per_pixel.push_back(dark);
  auto r = EmbreeRenderer::Create(scene.garment, scene.sim, RendererOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE((*r)->SetFrame(scene.world, scene.hands).ok());
  for (const Vec3d& eye : {Vec3d(0.7, 1.6, 1.0), Vec3d(-0.4, 0.62, -0.9)}) {  // above, and low
    const Camera c = TestCamera(eye, {0, scene.sim.table_top_m, 0});
    ViewImages flat, shaded;
    (*r)->Render(c, lights, Materials{}, &flat);
    (*r)->Render(c, per_pixel, Materials{}, &shaded);
    EXPECT_EQ(flat.mask, shaded.mask);
    EXPECT_EQ(flat.depth, shaded.depth);
    int differ = 0, garment_pixels = 0;
    for (size_t i = 0; i < flat.rgb.size(); ++i) {
      EXPECT_LE(std::abs(flat.rgb[i] - shaded.rgb[i]), 1) << "value " << i;
      differ += flat.rgb[i] != shaded.rgb[i];
    }
    for (const uint8_t m : flat.mask) garment_pixels += m == kMaskGarment;
    EXPECT_GT(garment_pixels, 3000);
    EXPECT_LT(differ, static_cast<int>(flat.rgb.size() / 1000));
  }
}

TEST(EmbreeRenderer, ImagesWhoseWidthIsNoMultipleOfFourAreFilledToTheLastColumn) {
  // Rays depend only on the pixel and the intrinsics, so images 641-643 pixels wide must equal the
  // first columns of a 644-wide one with the same intrinsics, up to their last column (the last
  // packet of each row sticks out of them).
  const GarmentScene scene = GarmentOnTable(0);
  const std::vector<Light> lights = ResolveLights(*LoadLights("default"), 0);
  for (bool half : {false, true}) {
    RendererOptions o;
    o.half_nocs = half;
    auto r = EmbreeRenderer::Create(scene.garment, scene.sim, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_TRUE((*r)->SetFrame(scene.world, scene.hands).ok());
    // The last columns look at the garment.
    Camera c = TestCamera({-0.25, 1.3, 0.4}, {-0.25, scene.sim.table_top_m, 0});
    c.width = 644;
    c.height = 21;
    c.cy = 10.3;  // the rows around the optical axis
    ViewImages wide;
    (*r)->Render(c, lights, Materials{}, &wide);
    int garment_in_last = 0;
    for (int width : {641, 642, 643}) {
      SCOPED_TRACE("width " + std::to_string(width) + (half ? ", half NOCS" : ""));
      c.width = width;
      ViewImages img;
      (*r)->Render(c, lights, Materials{}, &img);
      for (int v = 0; v < c.height; ++v) {
        for (int u = 0; u < width; ++u) {
          const size_t a = static_cast<size_t>(v) * width + u, b = static_cast<size_t>(v) * 644 + u;
          ASSERT_EQ(img.depth[a], wide.depth[b]) << u << ", " << v;
          ASSERT_EQ(img.mask[a], wide.mask[b]) << u << ", " << v;
          for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(img.rgb[3 * a + k], wide.rgb[3 * b + k]) << u << ", " << v;
            if (half) {
              ASSERT_EQ(img.nocs_half[3 * a + k], wide.nocs_half[3 * b + k]) << u << ", " << v;
            } else {
              const float x = img.nocs[3 * a + k], y = wide.nocs[3 * b + k];
              ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << u << ", " << v;
            }
          }
          garment_in_last += u == width - 1 && img.mask[a] == kMaskGarment;
        }
      }
    }
    EXPECT_GT(garment_in_last, 5) << "the last columns should see the garment";
  }
}

TEST(PixelRows, StreamBytesCopiesExactlyAtEveryAlignmentAndLength) {
  // Whole 64-byte lines go through streaming stores, a partial line at either end through
  // ordinary ones: every byte of the range arrives, none beside it is touched.
  std::vector<uint8_t> src(512);
  std::iota(src.begin(), src.end(), uint8_t{7});
  alignas(64) uint8_t dst[768];
  for (size_t offset = 0; offset < 64; ++offset) {
    for (size_t bytes : {0, 1, 15, 16, 63, 64, 65, 127, 128, 191, 256, 383, 384, 449}) {
      std::fill(std::begin(dst), std::end(dst), uint8_t{0xAB});
      StreamBytes(dst + offset, src.data() + (offset * 5) % 48, bytes);
      _mm_sfence();
      for (size_t i = 0; i < sizeof(dst); ++i) {
        const bool inside = i >= offset && i < offset + bytes;
        const uint8_t want = inside ? src[(offset * 5) % 48 + i - offset] : uint8_t{0xAB};
        ASSERT_EQ(dst[i], want) << "offset " << offset << ", " << bytes << " bytes, byte " << i;
      }
    }
  }
}

TEST(RenderConfig, PresetsAndRingDraws) {
  StatusOr<RigConfig> rig = LoadRig("vrfolding");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  const Vec3d target(0.1, 0.6, -0.05);
  const std::vector<Camera> a = ResolveCameras(*rig, 7, target),
                            b = ResolveCameras(*rig, 7, target),
                            other = ResolveCameras(*rig, 8, target);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].width, 640);
  EXPECT_NEAR(a[0].fx, 2308.8 * 640 / 2064, 1e-9);
  EXPECT_NE(a[0].cam_from_world.translation.x, other[0].cam_from_world.translation.x);
  double yaw0 = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    EXPECT_EQ(a[v].cam_from_world.translation.x, b[v].cam_from_world.translation.x);  // seeded
    const Vec3d eye = a[v].CenterInWorld(), d = eye - target;
    const double dist = Norm(d);
    EXPECT_GE(dist, 1.4 - 1e-9);
    EXPECT_LE(dist, 1.6 + 1e-9);
    const double pitch = std::asin(d.y / dist) * 180 / M_PI;
    EXPECT_GE(pitch, 40 - 1e-6);
    EXPECT_LE(pitch, 70 + 1e-6);
    const double yaw = std::atan2(d.x, d.z);
    if (v == 0) yaw0 = yaw;
    EXPECT_NEAR(std::remainder(yaw - yaw0 - v * M_PI / 2, 2 * M_PI), 0, 1e-9);  // 90 degrees apart
    EXPECT_NEAR(a[v].Project(target).x, a[v].cx, 1e-6);  // looking at the garment
  }
  StatusOr<RigConfig> scanner = LoadRig("scanner");
  ASSERT_TRUE(scanner.ok());
  EXPECT_EQ(ResolveCameras(*scanner, 0, target)[0].width, 2064);
  EXPECT_NEAR(ResolveCameras(*scanner, 0, target)[0].cx, 1036.6, 1e-9);
}

TEST(RenderConfig, BadJsonNamesTheField) {
  struct Case {
    std::string json, field;
  };
  const std::vector<Case> cases = {
      {R"({"schema": "vrg.rig/2", "cameras": []})", "'schema'"},
      {R"({"schema": "vrg.rig/1"})", "'cameras'"},
      {R"({"schema": "vrg.rig/1", "cameras": [{"width": 640, "height": 480, "fx": -1, "fy": 1, "cx": 1, "cy": 1, "look_at": {"eye": [0,1,0], "target": [0,0,0]}}]})",
       "'cameras[0].fx'"},
      {R"({"schema": "vrg.rig/1", "cameras": [{"width": 640, "height": 480, "fx": 1, "fy": 1, "cx": 1, "cy": 1, "cam_from_world": {"R": [1,0,0,0,1,0,0,0,2], "t": [0,0,0]}}]})",
       "'cameras[0].cam_from_world.R'"},
      {R"({"schema": "vrg.rig/1", "ring": {"views": 4, "distance_m": [1.6, 1.4], "pitch_deg": [40, 70], "intrinsics": {}}})",
       "'ring.distance_m'"},
  };
  for (const Case& c : cases) {
    StatusOr<RigConfig> r = ParseRig(nlohmann::json::parse(c.json), "rig.json");
    ASSERT_FALSE(r.ok()) << c.json;
    EXPECT_NE(r.status().message().find("rig.json: field " + c.field), std::string::npos)
        << r.status().message();
  }
  StatusOr<LightsConfig> l = ParseLights(
      nlohmann::json::parse(
          R"({"schema": "vrg.lights/1", "lights": [{"type": "laser", "intensity": 1}]})"),
      "l.json");
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find("l.json: field 'lights[0].type'"), std::string::npos)
      << l.status().message();
  EXPECT_FALSE(LoadRig("/nonexistent/rig.json").ok());
}

TEST(RenderConfig, PrintedConfigLoadsBackForEveryPreset) {
  const std::string dir = ::testing::TempDir();
  for (const char* preset : {"vrfolding", "scanner"}) {
    StatusOr<RigConfig> rig = LoadRig(preset);
    StatusOr<LightsConfig> lights = LoadLights("default");
    ASSERT_TRUE(rig.ok() && lights.ok());
    const std::string file = dir + "/" + preset + "_config.json";
    std::ofstream(file) << RenderConfigJson(*rig, *lights).dump(2);
    // The combined file works as --rig and as --lights.
    StatusOr<RigConfig> rig2 = LoadRig(file);
    StatusOr<LightsConfig> lights2 = LoadLights(file);
    ASSERT_TRUE(rig2.ok()) << rig2.status().ToString();
    ASSERT_TRUE(lights2.ok()) << lights2.status().ToString();
    EXPECT_EQ(rig2->source, rig->source);
    EXPECT_EQ(lights2->source, lights->source);
    EXPECT_EQ(ResolveCameras(*rig2, 7, {0, 0, 0})[1].cam_from_world.translation.x,
              ResolveCameras(*rig, 7, {0, 0, 0})[1].cam_from_world.translation.x);
  }
}

TEST(RenderConfig, UnknownPresetsAndBrokenJsonSayWhatAndWhere) {
  StatusOr<RigConfig> typo = LoadRig("vrfoldng");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("not a preset (vrfolding, scanner)"), std::string::npos)
      << typo.status().message();
  StatusOr<LightsConfig> dim = LoadLights("dim");
  ASSERT_FALSE(dim.ok());
  EXPECT_NE(dim.status().message().find("(default)"), std::string::npos);
  const std::string file = ::testing::TempDir() + "/broken_rig.json";
  std::ofstream(file) << "{\n  \"schema\": \"vrg.rig/1\",\n  \"seed\": 0,,\n}\n";
  StatusOr<RigConfig> broken = LoadRig(file);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("broken_rig.json:3:13: not valid JSON"),
            std::string::npos)
      << broken.status().message();
  // A combined file without the member asked for names it.
  std::ofstream(file) << R"({"schema": "vrg.render_config/1", "rig": {}})";
  StatusOr<LightsConfig> no_lights = LoadLights(file);
  ASSERT_FALSE(no_lights.ok());
  EXPECT_NE(no_lights.status().message().find("field 'lights'"), std::string::npos)
      << no_lights.status().message();
}

TEST(EmbreeRenderer, GarmentTextureFollowsThePatternCoordinates) {
  const std::string dir = ::testing::TempDir();
  // A 2x2 checker: red, green / blue, white.
  const std::vector<uint8_t> px = {200, 30, 30, 30, 200, 30, 30, 30, 200, 250, 250, 250};
  ASSERT_TRUE(WritePngRgb(dir + "/checker.png", 2, 2, px).ok());
  std::ofstream(dir + "/tex_lights.json") << R"({"schema": "vrg.lights/1",
    "lights": [{"type": "ambient", "intensity": 1.0}],
    "materials": {"garment_texture": {"path": "checker.png", "scale_m": 0.6}}})";
  StatusOr<LightsConfig> lights = LoadLights(dir + "/tex_lights.json");
  ASSERT_TRUE(lights.ok()) << lights.status().ToString();
  ASSERT_TRUE(lights->materials.garment_texture);
  // The quad spans one texture tile: pattern x in [0, 0.6] (u), z in [-0.6, 0] (v = -z / 0.6).
  const double y = 0.6;
  GarmentAsset g = Quad({Vec3d(0, y, -0.6), Vec3d(0.6, y, -0.6), Vec3d(0.6, y, 0), Vec3d(0, y, 0)});
  for (Vec3f& p : g.rest_positions) p = {p.x, 0, p.z};  // the pattern plane (canonical x, z)
  std::vector<Vec3f> world;
  for (const Vec3f& p : g.rest_positions) world.push_back({p.x, static_cast<float>(y), p.z});
  auto r = EmbreeRenderer::Create(g, DefaultClothSimOptions(Category::kTop), NoTable());
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE((*r)->SetFrame(world, {}).ok());
  const Camera c = TestCamera({0.3, 2.0, -0.3001}, {0.3, y, -0.3});
  ViewImages img;
  (*r)->Render(c, ResolveLights(*lights, 0), lights->materials, &img);
  for (const Vec2d& p :
       std::vector<Vec2d>{{0.15, -0.45}, {0.45, -0.45}, {0.15, -0.15}, {0.45, -0.15}}) {
    // u = x / 0.6, v = -z / 0.6: texel column = u >= 0.5, row = v >= 0.5.
    const Vec3d uv = c.Project({p.x, y, p.y});
    const size_t i = static_cast<size_t>(std::lround(uv.y)) * c.width + std::lround(uv.x);
    ASSERT_EQ(img.mask[i], kMaskGarment);
    const int col = p.x / 0.6 >= 0.5 ? 1 : 0, row = -p.y / 0.6 >= 0.5 ? 1 : 0;
    const int t = row * 2 + col;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(img.rgb[3 * i + k], px[3 * t + k], 1) << t;
  }
  // A missing texture names the field.
  std::ofstream(dir + "/bad_lights.json") << R"({"schema": "vrg.lights/1", "lights": [],
    "materials": {"garment_texture": {"path": "nope.png"}}})";
  StatusOr<LightsConfig> bad = LoadLights(dir + "/bad_lights.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("field 'materials.garment_texture.path'"),
            std::string::npos)
      << bad.status().message();
  // A texture outside the lights file's folder is refused without reading it, though it exists.
  std::filesystem::create_directories(dir + "/lights_sub");
  for (const std::string& path : {std::string("../checker.png"), dir + "/checker.png"}) {
    std::ofstream(dir + "/lights_sub/out.json")
        << R"({"schema": "vrg.lights/1", "lights": [], "materials": {"garment_texture": {"path": ")" +
               path + R"("}}})";
    StatusOr<LightsConfig> out = LoadLights(dir + "/lights_sub/out.json");
    ASSERT_FALSE(out.ok()) << path;
    EXPECT_NE(out.status().message().find("lies outside the lights file's folder"),
              std::string::npos)
        << out.status().message();
  }
}

}  // namespace
}  // namespace vrg
