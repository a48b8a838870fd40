#include "sim/garment/garment_gltf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/file_util.h"
#include "core/test_util.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

GarmentAsset Make(Category c, uint64_t seed) {
  GarmentOptions options;
  options.category = c;
  options.seed = seed;
  return *MakeProceduralGarment(options);
}

void ExpectSameAsset(const GarmentAsset& a, const GarmentAsset& b) {
  EXPECT_EQ(a.category, b.category);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.layer_gap_m, b.layer_gap_m);
  EXPECT_EQ(a.rest_positions, b.rest_positions);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.nocs, b.nocs);
  EXPECT_EQ(a.vertex_panel, b.vertex_panel);
  EXPECT_EQ(a.vertex_region, b.vertex_region);
  EXPECT_EQ(a.twin, b.twin);
  EXPECT_EQ(a.canonical_box.min, b.canonical_box.min);
  EXPECT_EQ(a.canonical_box.max, b.canonical_box.max);
}

TEST(GarmentGltfTest, RoundTripIsExactForEveryCategory) {
  const std::string dir = testing::ScratchDir("gltf_roundtrip");
  for (Category c : AllCategories()) {
    const GarmentAsset g = Make(c, 3);
    const std::string path = dir + "/" + CategoryName(c) + ".glb";
    ASSERT_TRUE(WriteGarmentGlb(g, path).ok());
    auto back = ReadGarmentGlb(path);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSameAsset(g, *back);
    // A re-encode of what was read gives the same bytes.
    EXPECT_EQ(*EncodeGarmentGlb(*back), *ReadFileToString(path));
  }
}

TEST(GarmentGltfTest, LargeSeedsSurviveExactly) {
  GarmentOptions options;
  options.category = Category::kSkirt;
  options.seed = 18446744073709551615ULL;  // 2^64 - 1: more than a double holds
  const std::string dir = testing::ScratchDir("gltf_seed");
  ASSERT_TRUE(WriteGarmentGlb(*MakeProceduralGarment(options), dir + "/s.glb").ok());
  EXPECT_EQ(*ReadGarmentGlb(dir + "/s.glb")->seed, options.seed);
}

TEST(GarmentGltfTest, IsAValidGlbContainer) {
  const std::string bytes = *EncodeGarmentGlb(Make(Category::kTop, 0));
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  uint32_t version, length, json_length, json_type;
  std::memcpy(&version, bytes.data() + 4, 4);
  std::memcpy(&length, bytes.data() + 8, 4);
  std::memcpy(&json_length, bytes.data() + 12, 4);
  std::memcpy(&json_type, bytes.data() + 16, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, bytes.size());
  EXPECT_EQ(json_type, 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(json_length % 4, 0u);
  const std::string json = bytes.substr(20, json_length);
  EXPECT_NE(json.find("\"POSITION\""), std::string::npos);
  EXPECT_NE(json.find("\"_NOCS\""), std::string::npos);
  EXPECT_NE(json.find("\"vrgarment\""), std::string::npos);
}

// Replaces `from` by `to` (same length) inside the file's bytes.
void Patch(const std::string& path, const std::string& from, const std::string& to) {
  ASSERT_EQ(from.size(), to.size());
  std::string bytes = *ReadFileToString(path);
  const size_t at = bytes.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  bytes.replace(at, from.size(), to);
  ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());
}

// Files written before worn shapes existed (format 1: no _WORN, no nocs_shape) read as garments
// whose NOCS is of the flat pattern.
TEST(GarmentGltfTest, FormatOneFilesReadAsFlatNocs) {
  const std::string dir = testing::ScratchDir("gltf_v1");
  GarmentAsset flat = Make(Category::kSkirt, 2);
  flat.worn_positions.clear();
  ASSERT_TRUE(WriteGarmentGlb(flat, dir + "/v1.glb").ok());
  Patch(dir + "/v1.glb", "\"format_version\":3", "\"format_version\":1");
  Patch(dir + "/v1.glb", "\"nocs_shape\":\"flat\"", "\"unused_key\":\"flat\"");
  auto g = ReadGarmentGlb(dir + "/v1.glb");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->nocs_shape(), NocsShape::kFlat);
  EXPECT_TRUE(g->worn_positions.empty());
  EXPECT_EQ(g->nocs, flat.nocs);
  EXPECT_EQ(&g->canonical_positions(), &g->rest_positions);
}

TEST(GarmentGltfTest, WornShapeRoundTripsBitForBit) {
  const std::string dir = testing::ScratchDir("gltf_worn");
  const GarmentAsset g = Make(Category::kTshirt, 5);
  ASSERT_EQ(g.nocs_shape(), NocsShape::kWorn);
  ASSERT_TRUE(WriteGarmentGlb(g, dir + "/t.glb").ok());
  auto back = ReadGarmentGlb(dir + "/t.glb");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->worn_positions, g.worn_positions);
  EXPECT_EQ(back->rest_positions, g.rest_positions);
  EXPECT_EQ(back->nocs, g.nocs);
}

TEST(GarmentGltfTest, BadFilesGiveErrorsNamingFileAndField) {
  const std::string dir = testing::ScratchDir("gltf_bad");
  const std::string good = dir + "/good.glb";
  ASSERT_TRUE(WriteGarmentGlb(Make(Category::kTrousers, 1), good).ok());
  const std::string bytes = *ReadFileToString(good);

  auto missing = ReadGarmentGlb(dir + "/missing.glb");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("missing.glb"), std::string::npos);

  const std::string truncated = dir + "/truncated.glb";
  ASSERT_TRUE(WriteFileAtomic(truncated, bytes.substr(0, bytes.size() / 2)).ok());
  auto t = ReadGarmentGlb(truncated);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("truncated.glb"), std::string::npos);

  const std::string garbage = dir + "/garbage.glb";
  testing::WriteText(garbage, std::string("\x01\x02 this is not gltf \xff", 22));
  auto gb = ReadGarmentGlb(garbage);
  ASSERT_FALSE(gb.ok());
  EXPECT_NE(gb.status().message().find("garbage.glb: not a readable glTF file"), std::string::npos)
      << gb.status().message();

  const std::string category = dir + "/category.glb";
  ASSERT_TRUE(WriteFileAtomic(category, bytes).ok());
  Patch(category, "\"Trousers\"", "\"Trouserz\"");
  auto c = ReadGarmentGlb(category);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find(
                "category.glb: field 'meshes[0].extras.vrgarment.category': unknown category"),
            std::string::npos)
      << c.status().message();

  const std::string version = dir + "/version.glb";
  ASSERT_TRUE(WriteFileAtomic(version, bytes).ok());
  Patch(version, "\"format_version\":3", "\"format_version\":7");
  auto v = ReadGarmentGlb(version);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("format_version': unsupported version"), std::string::npos)
      << v.status().message();

  const std::string worn = dir + "/worn.glb";
  ASSERT_TRUE(WriteFileAtomic(worn, bytes).ok());
  Patch(worn, "\"_WORN\"", "\"_WARN\"");
  auto w = ReadGarmentGlb(worn);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("worn.glb: field 'meshes[0].primitives[0].attributes._WORN': "
                                      "missing (nocs_shape is \"worn\")"),
            std::string::npos)
      << w.status().message();

  const std::string nan = dir + "/nan.glb";
  GarmentAsset with_nan = Make(Category::kTrousers, 1);
  with_nan.rest_positions[7].x = std::nanf("");
  ASSERT_TRUE(WriteGarmentGlb(with_nan, nan).ok());
  auto n = ReadGarmentGlb(nan);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(
      n.status().message().find(
          "nan.glb: field 'meshes[0].primitives[0].attributes.POSITION': vertex 7 is not finite"),
      std::string::npos)
      << n.status().message();

  const std::string labels = dir + "/labels.glb";
  ASSERT_TRUE(WriteFileAtomic(labels, bytes).ok());
  Patch(labels, "\"_LABELS\"", "\"_LABELZ\"");
  auto l = ReadGarmentGlb(labels);
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find("attributes._LABELS': missing"), std::string::npos)
      << l.status().message();
}

TEST(GarmentGltfTest, PlainGltfIsNotAGarmentButItsTrianglesLoadWithTransforms) {
  // One triangle in a node translated by (1, 2, 3) and scaled by 2.
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t idx[4] = {0, 1, 2, 0};
  std::string buf(reinterpret_cast<const char*>(pos), sizeof(pos));
  buf += std::string(reinterpret_cast<const char*>(idx), sizeof(idx));
  const std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
    "nodes":[{"mesh":0,"translation":[1,2,3],"scale":[2,2,2]}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                 {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
    "buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" +
                           testing::Base64(buf) + R"("}]})";
  const std::string dir = testing::ScratchDir("gltf_plain");
  const std::string path = dir + "/tri.gltf";
  testing::WriteText(path, json);

  auto garment = ReadGarmentGlb(path);
  ASSERT_FALSE(garment.ok());
  EXPECT_NE(garment.status().message().find("field 'meshes[0].extras.vrgarment': missing"),
            std::string::npos)
      << garment.status().message();

  auto soup = LoadGltfTriangles(path);
  ASSERT_TRUE(soup.ok()) << soup.status().ToString();
  ASSERT_EQ(soup->positions.size(), 3u);
  EXPECT_EQ(soup->positions[1], Vec3f(3, 2, 3));
  EXPECT_EQ(soup->positions[2], Vec3f(1, 4, 3));
  EXPECT_EQ(soup->faces.size(), 1u);
}

// A buffer URI is followed only inside the glTF file's folder: a sibling file loads; one reached
// by "../" or an absolute path is refused without revealing anything about it.
TEST(GarmentGltfTest, BufferUrisOutsideTheFilesFolderAreRefused) {
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string buf(reinterpret_cast<const char*>(pos), sizeof(pos));
  const std::string root = testing::ScratchDir("gltf_uri");
  const std::string dir = root + "/garments";
  std::filesystem::create_directories(dir);
  testing::WriteText(dir + "/tri.bin", buf);
  testing::WriteText(root + "/secret.bin", buf + "more bytes than the buffer says");
  auto gltf = [&](const std::string& uri) {
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],
      "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],
      "buffers":[{"byteLength":36,"uri":")" +
           uri + R"("}]})";
  };
  testing::WriteText(dir + "/inside.gltf", gltf("tri.bin"));
  auto inside = LoadGltfTriangles(dir + "/inside.gltf");
  ASSERT_TRUE(inside.ok()) << inside.status().ToString();
  EXPECT_EQ(inside->positions.size(), 3u);
  for (const std::string& uri : {std::string("../secret.bin"), root + "/secret.bin",
                                 std::string("../../../../../../etc/passwd")}) {
    SCOPED_TRACE(uri);
    testing::WriteText(dir + "/outside.gltf", gltf(uri));
    auto outside = LoadGltfTriangles(dir + "/outside.gltf");
    ASSERT_FALSE(outside.ok());
    const std::string& m = outside.status().message();
    EXPECT_NE(m.find("outside.gltf: not a readable glTF file"), std::string::npos) << m;
    EXPECT_NE(m.find("lies outside the glTF file's folder"), std::string::npos) << m;
    EXPECT_EQ(m.find("requestedBytes"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace vrg
