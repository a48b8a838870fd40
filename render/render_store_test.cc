#include "render/render_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/file_util.h"
#include "core/random.h"
#include "core/test_util.h"
#include "recording/recording_writer.h"
#include "render/fusion.h"
#include "render/image_files.h"
#include "render/render_preview.h"
#include "render/render_store_layout.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

double PointTriangleDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return Norm(p - ClosestPointOnTriangle(p, a, b, c));
}

struct Scene {
  GarmentAsset garment;
  ClothSimOptions sim;
  std::vector<Vec3f> world;  // a crumpled placement on the table
};

Scene MakeScene() {
  Scene s;
  GarmentOptions go;
  go.category = Category::kTop;
  go.target_vertices = 600;
  s.garment = *MakeProceduralGarment(go);
  s.sim = DefaultClothSimOptions(Category::kTop);
  const SimModel model = *CompileSimModel(s.garment, s.sim);
  const Rigid3d place = FlatOnTable(model, 0.01);
  for (const Vec3f& p : s.garment.rest_positions) {
    Vec3d w = place * ToDouble(p);
    w.y += 0.05 * std::sin(4 * w.x) * std::cos(3 * w.z);  // not flat: depth varies
    s.world.push_back(ToFloat(w));
  }
  return s;
}

// The scene seen by the vrfolding ring (video key 1, default lights).
void RenderRing(const Scene& s, std::vector<Camera>* cams, std::vector<ViewImages>* views) {
  auto r = EmbreeRenderer::Create(s.garment, s.sim, RendererOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE((*r)->SetFrame(s.world, {}).ok());
  Box3d box;
  for (const Vec3f& p : s.world) box.Extend(ToDouble(p));
  *cams = ResolveCameras(*LoadRig("vrfolding"), 1, box.Center());
  views->assign(cams->size(), ViewImages());
  const std::vector<Light> lights = ResolveLights(*LoadLights("default"), 1);
  for (size_t v = 0; v < cams->size(); ++v)
    (*r)->Render((*cams)[v], lights, Materials{}, &(*views)[v]);
}

TEST(Fusion, PointsLieOnTheMeshWithTheirNocs) {
  const Scene s = MakeScene();
  std::vector<Camera> cams;
  std::vector<ViewImages> views;
  ASSERT_NO_FATAL_FAILURE(RenderRing(s, &cams, &views));
  FusionOptions fo;
  fo.max_points = 3000;
  FusedCloud cloud;
  FusePointCloud(cams, views, fo, 5, &cloud);
  ASSERT_EQ(cloud.points.size(), 3000u);
  EXPECT_GT(cloud.candidates, 20000);
  int sum = 0;
  for (int c : cloud.view_counts) {
    EXPECT_GT(c, 300);  // every view sees the garment
    sum += c;
  }
  EXPECT_EQ(sum, 3000);
  // Distances to the deformed mesh, and the NOCS there vs the pixel's NOCS.
  double total = 0, worst = 0, nocs_worst = 0;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    ASSERT_EQ(cloud.cls[i], kPointGarment);
    const Vec3d p = ToDouble(cloud.points[i]);
    double best = INFINITY;
    Vec3d best_nocs;
    for (const auto& f : s.garment.faces) {
      const double d = PointTriangleDistance(p, ToDouble(s.world[f[0]]), ToDouble(s.world[f[1]]),
                                             ToDouble(s.world[f[2]]));
      if (d < best) {
        best = d;
        best_nocs = (ToDouble(s.garment.nocs[f[0]]) + ToDouble(s.garment.nocs[f[1]]) +
                     ToDouble(s.garment.nocs[f[2]])) /
                    3.0;
      }
    }
    total += best;
    worst = std::max(worst, best);
    nocs_worst = std::max(nocs_worst, Norm(ToDouble(cloud.nocs[i]) - best_nocs));
  }
  EXPECT_LT(total / cloud.points.size(), 0.5e-3);  // mean <= 0.5 mm
  EXPECT_LT(worst, 2e-3);
  // The pixel NOCS is within a triangle of the nearest triangle's centroid NOCS.
  EXPECT_LT(nocs_worst, 0.05);
  // Deterministic subset.
  FusedCloud again;
  FusePointCloud(cams, views, fo, 5, &again);
  EXPECT_EQ(again.points, cloud.points);
  FusePointCloud(cams, views, fo, 6, &again);
  EXPECT_NE(again.points, cloud.points);
}

TEST(Fusion, KeepsADistinctUniformSubsetInViewAndPixelOrder) {
  const Scene s = MakeScene();
  std::vector<Camera> cams;
  std::vector<ViewImages> views;
  ASSERT_NO_FATAL_FAILURE(RenderRing(s, &cams, &views));
  FusionOptions all;
  all.max_points = 0;
  FusedCloud every;
  FusePointCloud(cams, views, all, 5, &every);
  const size_t n = every.points.size();
  ASSERT_GT(n, 20000u);
  // A tenth (drawn), three quarters (the dropped quarter drawn), and all but one.
  for (const size_t k : {n / 10, 3 * n / 4, n - 1}) {
    FusionOptions o;
    o.max_points = static_cast<int>(k);
    FusedCloud c;
    FusePointCloud(cams, views, o, 5, &c);
    ASSERT_EQ(c.points.size(), k);
    // Every kept point is one of all the candidates, in the same order, none twice: a
    // subsequence of the full cloud.
    size_t j = 0;
    for (size_t i = 0; i < k; ++i) {
      while (j < n && !(every.points[j] == c.points[i] && every.view[j] == c.view[i])) ++j;
      ASSERT_LT(j, n) << "point " << i << " is not a candidate after the previous one";
      ++j;
    }
    // Uniform: each view keeps its share of the candidates (hypergeometric, within 5 sigma).
    const double f = static_cast<double>(k) / static_cast<double>(n);
    for (size_t v = 0; v < cams.size(); ++v) {
      const double m = every.view_counts[v];
      const double sigma = std::sqrt(m * f * (1 - f)) + 1;
      EXPECT_NEAR(c.view_counts[v], m * f, 5 * sigma) << "view " << v << ", k " << k;
    }
  }
}

TEST(Zarr, HalfConversionRoundsToNearestEven) {
  // Every finite half round-trips exactly.
  for (uint32_t h = 0; h < 65536; ++h) {
    const float f = HalfToFloat(static_cast<uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(HalfToFloat(FloatToHalf(f))));
      continue;
    }
    ASSERT_EQ(FloatToHalf(f), h) << h;
  }
  // Random floats go to the nearest half (ties to even).
  Rng rng(3);
  for (int i = 0; i < 20000; ++i) {
    const float f =
        static_cast<float>(rng.Uniform(-70000, 70000) * std::pow(10.0, -rng.Uniform(0, 8)));
    const uint16_t h = FloatToHalf(f);
    const float hf = HalfToFloat(h);
    if (std::isinf(hf)) continue;
    const float up = HalfToFloat(static_cast<uint16_t>(h + 1)),
                down = HalfToFloat(static_cast<uint16_t>(h - 1));
    EXPECT_LE(std::abs(hf - f), std::abs(up - f) + 1e-12f) << f;
    if ((h & 0x7fff) != 0) {
      EXPECT_LE(std::abs(hf - f), std::abs(down - f) + 1e-12f) << f;
    }
  }
  // The array version (F16C where the CPU has it) agrees with the scalar one everywhere.
  std::vector<float> fs;
  for (uint32_t h = 0; h < 65536; ++h) fs.push_back(HalfToFloat(static_cast<uint16_t>(h)));
  for (int i = 0; i < 100000; ++i)
    fs.push_back(static_cast<float>(rng.Uniform(-1e5, 1e5) * std::pow(10.0, -rng.Uniform(0, 9))));
  std::vector<uint16_t> hs(fs.size());
  FloatsToHalves(fs.data(), fs.size(), hs.data());
  for (size_t i = 0; i < fs.size(); ++i) {
    if (std::isnan(fs[i])) {
      EXPECT_TRUE(std::isnan(HalfToFloat(hs[i])));
    } else {
      ASSERT_EQ(hs[i], FloatToHalf(fs[i])) << fs[i];
    }
  }
  EXPECT_EQ(FloatToHalf(1.0f), 0x3c00);
  EXPECT_EQ(FloatToHalf(-2.0f), 0xc000);
  EXPECT_EQ(FloatToHalf(65520.f), 0x7c00);  // rounds to inf
  EXPECT_TRUE(std::isnan(HalfToFloat(FloatToHalf(std::numeric_limits<float>::quiet_NaN()))));
}

TEST(RenderStore, FrameSelectionAtFps) {
  std::vector<int64_t> t;
  for (int i = 0; i < 50; ++i) t.push_back(1000 + 40'000'000LL * i + (i % 3) * 4'166'667);
  const std::vector<int64_t> s = SelectFrames(t, 10);
  // 25 Hz -> 10 Hz over 2 s: 20 frames, every 2.5 recorded frames.
  EXPECT_EQ(s.size(), 20u);
  for (size_t k = 0; k < s.size(); ++k) {
    EXPECT_GE(t[s[k]] - t[0], static_cast<int64_t>(k) * 100'000'000 - 1);
    EXPECT_LT(t[s[k]] - t[0], static_cast<int64_t>(k) * 100'000'000 + 50'000'000);
  }
  EXPECT_EQ(SelectFrames(t, 25).size(), 50u);
}

std::string WriteRecording(const std::string& dir, const Scene& s, int frames) {
  RecordingHeader h;
  h.episode_id = "folding_Top_000009";
  h.task = "folding";
  h.garment = s.garment;
  h.sim = s.sim;
  h.seed = 9;
  h.input_source = "scripted";
  const std::string path = dir + "/rec.vrgrec";
  auto w = RecordingWriter::Create(path, h, {});
  EXPECT_TRUE(w.ok());
  for (int i = 0; i < frames; ++i) {
    FrameRecord f;
    f.time_ns = 40'000'000LL * i;
    f.positions = s.world;
    for (Vec3f& p : f.positions) p.y += 0.002f * static_cast<float>(i);
    f.grip_vertex_ids = {std::vector<int32_t>{-1}, std::vector<int32_t>{4, 5}};
    f.events_json = "[]";
    EXPECT_TRUE((*w)->AppendFrame(f).ok());
  }
  EXPECT_TRUE((*w)->Close(nullptr).ok());
  return path;
}

TEST(RenderStore, RendersResumesAndRefusesOtherSettings) {
  const std::string dir = testing::ScratchDir("render_store");
  const Scene s = MakeScene();
  const std::string rec = WriteRecording(dir, s, 13);
  const RigConfig rig = *LoadRig("vrfolding");
  const LightsConfig lights = *LoadLights("default");
  RenderJobOptions o;
  o.fusion.max_points = 5000;
  o.preview_png = dir + "/sheet.png";
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/store.zarr");
  ASSERT_TRUE(store.ok());
  StatusOr<RenderReport> r = RenderRecording(rec, rig, lights, o, *store, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 5);  // 13 frames at 25 Hz = 0.48 s -> 0, 0.1, ..., 0.4 s
  EXPECT_EQ(r->frames_rendered, 5);
  StatusOr<nlohmann::json> attrs = store->ReadAttributes("folding_Top_000009");
  ASSERT_TRUE(attrs.ok());
  EXPECT_TRUE((*attrs)["complete"].get<bool>());
  EXPECT_EQ((*attrs)["source_frame_indices"], nlohmann::json({0, 3, 5, 8, 10}));
  // Again: everything is there.
  o.preview_png.clear();
  r = RenderRecording(rec, rig, lights, o, *store, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames_skipped, 5);
  EXPECT_EQ(r->frames_rendered, 0);
  // A killed render: remove two frames' completion chunks; only those are rendered again.
  ASSERT_EQ(std::remove((dir + "/store.zarr/folding_Top_000009/frame_index/2").c_str()), 0);
  ASSERT_EQ(std::remove((dir + "/store.zarr/folding_Top_000009/frame_index/4").c_str()), 0);
  r = RenderRecording(rec, rig, lights, o, *store, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames_rendered, 2);
  EXPECT_EQ(r->frames_skipped, 3);
  // Other settings into the same store: refused, nothing overwritten.
  RenderJobOptions other = o;
  other.fps = 5;
  r = RenderRecording(rec, rig, lights, other, *store, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("other settings"), std::string::npos) << r.status().message();
}

// The preview shows the frame where the garment covers most of the table, or the one asked for,
// with the phase it falls in.
TEST(RenderPreview, PicksTheMostSpreadFrameOrTheChosenOne) {
  const std::string dir = testing::ScratchDir("render_preview");
  const Scene s = MakeScene();
  RecordingHeader h;
  h.episode_id = "folding_Top_000009";
  h.task = "folding";
  h.garment = s.garment;
  h.sim = s.sim;
  h.input_source = "scripted";
  const std::string path = dir + "/rec.vrgrec";
  auto w = RecordingWriter::Create(path, h, {});
  ASSERT_TRUE(w.ok());
  for (int i = 0; i < 13; ++i) {
    FrameRecord f;
    f.time_ns = 40'000'000LL * i;
    f.positions = s.world;
    const float spread = i == 8 ? 1.5f : 1.0f;  // frame 8 lies widest
    for (Vec3f& p : f.positions) p = {p.x * spread, p.y, p.z * spread};
    f.grip_vertex_ids = {std::vector<int32_t>{-1}, std::vector<int32_t>{-1}};
    f.events_json = i == 0   ? R"([{"type": "phase", "name": "settle"}])"
                    : i == 6 ? R"([{"type": "phase", "name": "fold left-right"}])"
                             : "[]";
    ASSERT_TRUE((*w)->AppendFrame(f).ok());
  }
  ASSERT_TRUE((*w)->Close(nullptr).ok());
  auto reader = RecordingReader::Open(path);
  ASSERT_TRUE(reader.ok());
  const std::vector<int64_t> selected = {0, 3, 5, 8, 10};
  StatusOr<PreviewPick> pick = ChoosePreviewFrame(**reader, selected, -1);
  ASSERT_TRUE(pick.ok()) << pick.status().ToString();
  EXPECT_EQ(pick->k, 3);
  EXPECT_EQ(pick->frame, 8);
  EXPECT_NEAR(pick->time_s, 0.32, 1e-9);
  EXPECT_EQ(pick->phase, "fold left-right");
  pick = ChoosePreviewFrame(**reader, selected, 1);
  ASSERT_TRUE(pick.ok());
  EXPECT_EQ(pick->k, 1);
  EXPECT_EQ(pick->frame, 3);
  EXPECT_EQ(pick->phase, "settle");
  EXPECT_EQ(ChoosePreviewFrame(**reader, selected, 99)->k, 4);  // clamped to the last
}

TEST(Zarr, ChunkKeysFlatOrNestedAndABadSeparatorNamed) {
  const std::string dir = testing::ScratchDir("zarr_keys");
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/s.zarr");
  ASSERT_TRUE(store.ok());
  ZarrArraySpec spec;
  spec.shape = {3, 2, 4};
  spec.chunks = {1, 1, 4};
  spec.dtype = ZarrDtype::kI4;
  const int32_t values[4] = {1, -2, 3, 4};
  for (char sep : {'.', '/'}) {
    spec.separator = sep;
    const std::string name = sep == '.' ? "flat" : "nested";
    ASSERT_TRUE(store->CreateArray(name, spec).ok());
    ASSERT_TRUE(store->WriteChunk(name, spec, {2, 1, 0}, values, sizeof(values)).ok());
    const std::string key = dir + "/s.zarr/" + name + (sep == '.' ? "/2.1.0" : "/2/1/0");
    EXPECT_TRUE(ReadFileToString(key).ok()) << key;
    StatusOr<ZarrArraySpec> back = store->ReadArraySpec(name);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->separator, sep);
    EXPECT_TRUE(store->ChunkExists(name, *back, {2, 1, 0}));
    EXPECT_FALSE(store->ChunkExists(name, *back, {1, 1, 0}));
    StatusOr<std::string> chunk = store->ReadChunk(name, *back, {2, 1, 0});
    ASSERT_TRUE(chunk.ok());
    EXPECT_EQ(*chunk, std::string(reinterpret_cast<const char*>(values), sizeof(values)));
  }
  // zarr v2 knows only "." and "/".
  const std::string zarray = dir + "/s.zarr/flat/.zarray";
  nlohmann::json j = nlohmann::json::parse(*ReadFileToString(zarray));
  j["dimension_separator"] = "_";
  ASSERT_TRUE(WriteFileAtomic(zarray, j.dump()).ok());
  StatusOr<ZarrArraySpec> bad = store->ReadArraySpec("flat");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("flat/.zarray"), std::string::npos);
  EXPECT_NE(bad.status().message().find("dimension_separator"), std::string::npos);
}

// A store from before flat chunk keys (every array nested with "/") resumes with nested keys.
TEST(RenderStore, ResumesAStoreWithNestedChunkKeys) {
  const std::string dir = testing::ScratchDir("render_store_nested");
  const std::string rec = WriteRecording(dir, MakeScene(), 13);
  RenderJobOptions o;
  o.fusion.max_points = 5000;
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/store.zarr");
  ASSERT_TRUE(store.ok());
  const RigConfig rig = *LoadRig("vrfolding");
  const LightsConfig lights = *LoadLights("default");
  ASSERT_TRUE(RenderRecording(rec, rig, lights, o, *store, nullptr).ok());
  // Rewrite the group as older stores lay it out: "/" in every .zarray, chunk files nested.
  namespace fs = std::filesystem;
  const std::string group = dir + "/store.zarr/folding_Top_000009";
  const std::string g = "folding_Top_000009/";
  int arrays = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(group)) {
    if (e.path().filename() != ".zarray") continue;
    const fs::path array_dir = e.path().parent_path();
    const std::string name = g + fs::relative(array_dir, group).string();
    StatusOr<ZarrArraySpec> spec = store->ReadArraySpec(name);
    ASSERT_TRUE(spec.ok()) << spec.status().ToString();
    ASSERT_EQ(spec->separator, '.') << name;
    spec->separator = '/';
    ASSERT_TRUE(store->CreateArray(name, *spec).ok());
    std::vector<fs::path> chunks;
    for (const fs::directory_entry& c : fs::directory_iterator(array_dir)) {
      if (c.is_regular_file() && c.path().filename().string()[0] != '.') chunks.push_back(c.path());
    }
    for (const fs::path& c : chunks) {
      std::string nested = c.filename().string();
      std::replace(nested.begin(), nested.end(), '.', '/');
      fs::create_directories((array_dir / nested).parent_path());
      fs::rename(c, array_dir / nested);
    }
    ++arrays;
  }
  EXPECT_EQ(arrays, 22);  // 17 per-frame arrays, 5 static ones
  const std::string rgb2 = group + "/rgb/2/3/0/0/0";
  StatusOr<std::string> before = ReadFileToString(rgb2);
  ASSERT_TRUE(before.ok());
  ASSERT_EQ(std::remove((group + "/frame_index/2").c_str()), 0);
  ASSERT_EQ(std::remove(rgb2.c_str()), 0);
  StatusOr<RenderReport> r = RenderRecording(rec, rig, lights, o, *store, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames_rendered, 1);
  EXPECT_EQ(r->frames_skipped, 4);
  // Frame 2 went back to the nested keys, the same bytes; no flat key appeared beside them.
  StatusOr<std::string> after = ReadFileToString(rgb2);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(*after, *before);
  EXPECT_TRUE(ReadFileToString(group + "/frame_index/2").ok());
  EXPECT_FALSE(fs::exists(group + "/rgb/2.3.0.0.0"));
  EXPECT_FALSE(fs::exists(group + "/point_cloud/points/2.0.0"));
  EXPECT_TRUE(fs::exists(group + "/point_cloud/points/2/0/0"));
}

TEST(RenderStore, PerViewFilesMatchTheRenderAndResume) {
  const std::string dir = testing::ScratchDir("render_files");
  const Scene s = MakeScene();
  const std::string rec = WriteRecording(dir, s, 6);
  const RigConfig rig = *LoadRig("vrfolding");
  const LightsConfig lights = *LoadLights("default");
  RenderJobOptions o;
  o.format = RenderFormat::kFiles;
  StatusOr<ZarrStore> out = ZarrStore::Open(dir + "/files", /*zarr_root=*/false);
  ASSERT_TRUE(out.ok());
  StatusOr<RenderReport> r = RenderRecording(rec, rig, lights, o, *out, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 3);
  const std::string f1 = dir + "/files/folding_Top_000009/000001";
  StatusOr<std::string> meta_text = ReadFileToString(f1 + "/meta.json");
  ASSERT_TRUE(meta_text.ok());
  const nlohmann::json meta = nlohmann::json::parse(*meta_text);
  EXPECT_EQ(meta["source_frame_index"], 3);
  EXPECT_EQ(meta["right_grip_vertex_id"], nlohmann::json({4, 5}));
  // The EXR depth is exactly what the renderer produced for that view.
  auto renderer = EmbreeRenderer::Create(s.garment, s.sim, o.renderer);
  ASSERT_TRUE(renderer.ok());
  std::vector<Vec3f> pos = s.world;
  for (Vec3f& p : pos) p.y += 0.002f * 3;
  ASSERT_TRUE((*renderer)->SetFrame(pos, {}).ok());
  Box3d box;
  for (const Vec3f& p : s.world) box.Extend(ToDouble(p));
  const std::vector<Camera> cams =
      ResolveCameras(rig, VideoKey("folding_Top_000009"), box.Center());
  ViewImages view;
  (*renderer)->Render(cams[2], ResolveLights(lights, VideoKey("folding_Top_000009")),
                      lights.materials, &view);
  int w = 0, h = 0;
  StatusOr<std::vector<float>> depth = ReadDepthExr(f1 + "/cam2/depth.exr", &w, &h);
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  ASSERT_EQ(w, 640);
  ASSERT_EQ(h, 480);
  EXPECT_EQ(*depth, std::vector<float>(view.depth.begin(), view.depth.end()));
  for (const char* f : {"/cam0/rgb.png", "/cam0/mask.png", "/cam3/nocs.exr"}) {
    EXPECT_TRUE(ReadFileToString(f1 + f).ok()) << f;
  }
  r = RenderRecording(rec, rig, lights, o, *out, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames_skipped, 3);
  EXPECT_FALSE(ReadDepthExr(f1 + "/meta.json", &w, &h).ok());  // not an EXR: a clear error
}

}  // namespace

// The layout's table is complete, in enum order, and schemas/RENDER_STORE.md lists exactly its
// arrays with the same shape, dtype, fill, chunking and content.
TEST(RenderStoreLayout, SchemaMatchesTheTable) {
  const std::vector<RenderArrayInfo>& arrays = RenderStoreArrays();
  for (size_t i = 0; i < arrays.size(); ++i) {
    EXPECT_EQ(static_cast<size_t>(arrays[i].id), i) << arrays[i].name << " out of enum order";
  }
  const std::vector<std::vector<std::string>> rows = testing::MarkdownTableRows(
      std::string(VRG_SCHEMAS) + "/RENDER_STORE.md", "| array | shape |");
  ASSERT_EQ(rows.size(), arrays.size()) << "arrays in schemas/RENDER_STORE.md";
  for (size_t i = 0; i < rows.size(); ++i) {
    const RenderArrayInfo& a = arrays[i];
    ASSERT_EQ(rows[i].size(), 6u) << "row " << i;
    const std::string dtype = std::string(ZarrDtypeString(a.dtype)).substr(1);
    const std::string fill = a.fill.is_string() ? a.fill.get<std::string>() : a.fill.dump();
    const std::string chunks = a.chunk_per_view ? "frame, view" : a.per_frame ? "frame" : "one";
    EXPECT_EQ(rows[i][0], "`" + std::string(a.name) + "`");
    EXPECT_EQ(rows[i][1], testing::ShapeAsDocumented(a.shape)) << a.name;
    EXPECT_EQ(rows[i][2], dtype) << a.name;
    EXPECT_EQ(rows[i][3], fill) << a.name;
    EXPECT_EQ(rows[i][4], chunks) << a.name;
    EXPECT_EQ(rows[i][5], a.meaning) << a.name;
  }
}

// A rendered store holds every array of the table with the shape, chunks and dtype it gives.
TEST(RenderStoreLayout, AStoreHoldsEveryArrayOfTheTable) {
  const std::string dir = testing::ScratchDir("render_store_layout");
  const Scene s = MakeScene();
  const std::string rec = WriteRecording(dir, s, 6);
  RenderJobOptions o;
  o.fusion.max_points = 3000;
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/store.zarr");
  ASSERT_TRUE(store.ok());
  StatusOr<RenderReport> r =
      RenderRecording(rec, *LoadRig("vrfolding"), *LoadLights("default"), o, *store, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  RenderStoreDims d;
  d.frames = r->frames, d.views = 4, d.height = 480, d.width = 640, d.points = 3000;
  d.vertices = s.garment.vertex_count();
  d.triangles = static_cast<int64_t>(s.garment.faces.size());
  for (const RenderArrayInfo& a : RenderStoreArrays()) {
    if (a.optional) {  // not without a depth-noise model
      EXPECT_FALSE(store->ReadArraySpec("folding_Top_000009/" + std::string(a.name)).ok());
      continue;
    }
    StatusOr<ZarrArraySpec> spec =
        store->ReadArraySpec("folding_Top_000009/" + std::string(a.name));
    ASSERT_TRUE(spec.ok()) << spec.status().ToString();
    const ZarrArraySpec want = RenderArraySpec(a.id, d);
    EXPECT_EQ(spec->shape, want.shape) << a.name;
    EXPECT_EQ(spec->chunks, want.chunks) << a.name;
    EXPECT_EQ(spec->dtype, a.dtype) << a.name;
    EXPECT_EQ(spec->fill_value, a.fill) << a.name;
  }
}

}  // namespace vrg
