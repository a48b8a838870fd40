#include "sim/garment/garment_import.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/file_util.h"
#include "core/test_util.h"
#include "sim/garment/canonical_box.h"
#include "sim/garment/garment_generator.h"
#include "sim/garment/garment_gltf.h"

namespace vrg {
namespace {

std::string ObjText(const std::vector<Vec3f>& p, const std::vector<std::array<int32_t, 3>>& f,
                    bool y_up = false) {
  std::string s = "# written by garment_import_test\n";
  char line[128];
  for (const Vec3f& v : p) {
    // Canonical (x, y, z) in a y-up file is (x, z, -y).
    if (y_up) {
      std::snprintf(line, sizeof(line), "v %.9g %.9g %.9g\n", v.x, v.z, -v.y);
    } else {
      std::snprintf(line, sizeof(line), "v %.9g %.9g %.9g\n", v.x, v.y, v.z);
    }
    s += line;
  }
  for (const auto& t : f) {
    std::snprintf(line, sizeof(line), "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    s += line;
  }
  return s;
}

GarmentAsset Shirt() {
  GarmentOptions options;
  options.category = Category::kTshirt;
  options.seed = 4;
  return *MakeProceduralGarment(options);
}

ImportOptions Options(Category c) {
  ImportOptions o;
  o.category = c;
  return o;
}

// A flat pattern inflated as the generator does it.
ImportOptions FlatOptions(const GarmentAsset& g) {
  ImportOptions o = Options(g.category);
  o.shape = ImportShape::kFlat;
  o.worn.body_half_depth_m = BodyHalfDepth(g.category, g.params);
  return o;
}

TEST(GarmentImportTest, GlbRoundTripGivesSameVerticesFacesAndNocs) {
  const std::string dir = testing::ScratchDir("import_glb");
  const GarmentAsset g = Shirt();
  ASSERT_TRUE(WriteGarmentGlb(g, dir + "/shirt.glb").ok());
  std::vector<std::string> warnings;
  auto imported = ImportGarmentMesh(dir + "/shirt.glb", FlatOptions(g), &warnings);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(imported->rest_positions, g.rest_positions);
  EXPECT_EQ(imported->faces, g.faces);
  EXPECT_EQ(imported->worn_positions, g.worn_positions);
  EXPECT_EQ(imported->nocs, g.nocs);
  EXPECT_EQ(imported->source, "imported");
  EXPECT_FALSE(imported->seed.has_value());
  // Imported garments write and read back like generated ones.
  ASSERT_TRUE(WriteGarmentGlb(*imported, dir + "/again.glb").ok());
  auto again = ReadGarmentGlb(dir + "/again.glb");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->nocs, g.nocs);
  // Labels come back from the geometry (garment_labels_test.cc measures how well); twins do not.
  EXPECT_EQ(again->vertex_panel, imported->vertex_panel);
  EXPECT_NE(std::count(again->vertex_panel.begin(), again->vertex_panel.end(), Panel::kFront), 0);
  EXPECT_EQ(again->twin[0], -1);
}

TEST(GarmentImportTest, ObjImportMatchesAndConvertsYUp) {
  const std::string dir = testing::ScratchDir("import_obj");
  const GarmentAsset g = Shirt();
  testing::WriteText(dir + "/z.obj", ObjText(g.rest_positions, g.faces));
  testing::WriteText(dir + "/y.obj", ObjText(g.rest_positions, g.faces, /*y_up=*/true));
  ImportOptions y_up = FlatOptions(g);
  y_up.up = UpAxis::kY;
  for (const auto& [file, options] :
       {std::make_pair(dir + "/z.obj", FlatOptions(g)), std::make_pair(dir + "/y.obj", y_up)}) {
    SCOPED_TRACE(file);
    auto imported = ImportGarmentMesh(file, options);
    ASSERT_TRUE(imported.ok()) << imported.status().ToString();
    ASSERT_EQ(imported->vertex_count(), g.vertex_count());
    EXPECT_EQ(imported->faces, g.faces);
    for (int64_t i = 0; i < g.vertex_count(); ++i) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(imported->rest_positions[i][k], g.rest_positions[i][k], 1e-6);
        // The OBJ's printed positions differ in the last digits; so does their inflation.
        ASSERT_NEAR(imported->nocs[i][k], g.nocs[i][k], 1e-4);
      }
    }
  }
}

// A mesh of a garment as worn (CLOTH3D-style) is its own canonical shape: rest and worn positions
// are the mesh, NOCS is the mesh in the category box.
TEST(GarmentImportTest, WornMeshesKeepTheirShapeAsTheCanonicalOne) {
  const std::string dir = testing::ScratchDir("import_worn");
  const GarmentAsset g = Shirt();
  testing::WriteText(dir + "/worn.obj", ObjText(g.worn_positions, g.faces));
  auto imported = ImportGarmentMesh(dir + "/worn.obj", Options(Category::kTshirt));
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  EXPECT_EQ(imported->nocs_shape(), NocsShape::kWorn);
  EXPECT_EQ(imported->worn_positions, imported->rest_positions);
  for (int64_t i = 0; i < g.vertex_count(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(imported->nocs[i][k], g.nocs[i][k], 1e-6);
  }
  // The same mesh taken as a flat pattern has no fold between a -y and a +y layer to inflate.
  ImportOptions flat = Options(Category::kTshirt);
  flat.shape = ImportShape::kFlat;
  testing::WriteText(dir + "/sheet.obj", "v 0 0 0\nv 0.1 0 0\nv 0.1 0 0.1\nf 1 2 3\n");
  auto sheet = ImportGarmentMesh(dir + "/sheet.obj", flat);
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("sheet.obj: worn shape: no seam joins"),
            std::string::npos)
      << sheet.status().message();
}

// Numbers tinyobjloader would read as 0 or wrap around are errors naming the line and the token.
TEST(GarmentImportTest, ObjNumbersThatAreNotNumbersAreRefusedWithTheirLine) {
  const std::string dir = testing::ScratchDir("import_numbers");
  const std::string ok_lines = "v 0 0 0\nv 0.1 0 0\n";
  const struct {
    std::string text, expected;
  } cases[] = {
      {ok_lines + "v nan 0 0.1\nf 1 2 3\n", "line 3: vertex coordinate 'nan' is not a finite"},
      {ok_lines + "v abc 0 0.1\nf 1 2 3\n", "line 3: vertex coordinate 'abc'"},
      {ok_lines + "v 1e999 0 0.1\nf 1 2 3\n", "line 3: vertex coordinate '1e999'"},
      {ok_lines + "v 0 0 0.1\nf 4294967297 2 3\n", "line 4: face index '4294967297' is not"},
      {ok_lines + "v 0 0 0.1\nf 0 2 3\n", "line 4: face index '0'"},
      {ok_lines + "v 0 0 0.1\nf 1/x 2 three\n", "line 4: face index 'three'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.expected);
    testing::WriteText(dir + "/bad.obj", c.text);
    auto r = ImportGarmentMesh(dir + "/bad.obj", Options(Category::kTop));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("bad.obj: " + c.expected), std::string::npos)
        << r.status().message();
  }
  // Negative (relative) indices and texture/normal indices are valid OBJ.
  testing::WriteText(dir + "/rel.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0 0.1\nvt 0 0\nf -3/1 -2/1 -1/1\n");
  EXPECT_TRUE(ImportGarmentMesh(dir + "/rel.obj", Options(Category::kTop)).ok());
}

TEST(GarmentImportTest, CustomBoxAndRepairs) {
  const std::string dir = testing::ScratchDir("import_box");
  // A 1 m square with a duplicated corner (as exporters split vertices) and one orphan vertex.
  testing::WriteText(dir + "/sq.obj",
                     "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 1 0 1\nv 9 9 9\nf 1 2 3\nf 1 5 4\n");
  ImportOptions o = Options(Category::kSkirt);
  o.canonical_box = Box3d({0, -0.5, 0}, {2, 0.5, 1});
  std::vector<std::string> warnings;
  auto g = ImportGarmentMesh(dir + "/sq.obj", o, &warnings);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->vertex_count(), 4);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[0].find("welded 1 duplicate"), std::string::npos);
  EXPECT_NE(warnings[1].find("removed 1 vertices"), std::string::npos);
  EXPECT_NE(warnings[2].find("no front/back panels"), std::string::npos);  // a single sheet
  // Centre (1, 0, 0.5), longest edge 2: x = 1 -> 0.5; z = 1 -> 0.75.
  EXPECT_FLOAT_EQ(g->nocs[2].x, 0.5f);
  EXPECT_FLOAT_EQ(g->nocs[2].y, 0.5f);
  EXPECT_FLOAT_EQ(g->nocs[2].z, 0.75f);
}

struct BadCase {
  std::string name;
  std::string file;     // relative to the scratch dir
  std::string content;  // empty: do not create the file
  std::string expect;   // substring of the error message
};

TEST(GarmentImportTest, BadMeshesGiveClearErrors) {
  const std::string dir = testing::ScratchDir("import_bad");
  const GarmentAsset shirt = Shirt();
  const std::string glb = *EncodeGarmentGlb(shirt);
  const std::vector<BadCase> cases = {
      {"missing", "nope.obj", "", "nope.obj: no such file"},
      {"unsupported", "mesh.stl", "solid x\n", "unsupported file type '.stl'"},
      {"binary garbage", "garbage.obj", std::string("\x7f\x45\x4c\x46\x00\x01", 6), "NUL byte"},
      {"no faces", "empty.obj", "hello world\nv 0 0 0\n", "no faces found"},
      {"bad index", "index.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0 0.1\nf 1 2 9\n", "index.obj"},
      {"truncated glb", "cut.glb", glb.substr(0, glb.size() / 3), "cut.glb: not a readable glTF"},
      {"degenerate", "flat.obj",
       "v 0 0 0\nv 0.2 0 0\nv 0.1 0 0.0000001\nv 0 0 0.2\nf 1 2 3\nf 1 3 4\n",
       "degenerate triangle: face 0"},
      {"repeated vertex", "rep.obj", "v 0 0 0\nv 0.2 0 0\nv 0 0 0.2\nf 1 2 2\nf 1 2 3\n",
       "uses one vertex twice"},
      {"non-manifold", "fin.obj",
       "v 0 0 0\nv 0.2 0 0\nv 0.1 0 0.2\nv 0.1 0 -0.2\nv 0.1 0.2 0.1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
       "non-manifold mesh: edge (0, 1)"},
      {"bow tie", "bowtie.obj",
       "v 0 0 0\nv 0.2 0 0\nv 0.2 0 0.2\nv -0.2 0 0\nv -0.2 0 -0.2\nf 1 2 3\nf 1 4 5\n",
       "non-manifold mesh: vertex 0"},
      {"flipped", "flip.obj", "v 0 0 0\nv 0.2 0 0\nv 0.2 0 0.2\nv 0 0 0.2\nf 1 2 3\nf 1 4 3\n",
       "inconsistently oriented faces at edge (0, 2)"},
      {"outside box", "far.obj", "v 5 0 0\nv 5.2 0 0\nv 5 0 0.2\nf 1 2 3\n",
       "vertex 0 at (5, 0, 0) m lies outside the canonical box"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir + "/" + c.file;
    if (!c.content.empty()) testing::WriteText(path, c.content);
    auto r = ImportGarmentMesh(path, Options(Category::kTshirt));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(c.file), std::string::npos) << "names the file";
  }
  // Too many vertices.
  testing::WriteText(dir + "/big.obj", ObjText(shirt.rest_positions, shirt.faces));
  ImportOptions small = Options(Category::kTshirt);
  small.max_vertices = 1000;
  auto big = ImportGarmentMesh(dir + "/big.obj", small);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.status().message().find("more than the limit of 1000"), std::string::npos)
      << big.status().message();
  // Bad options.
  ImportOptions bad = Options(Category::kTshirt);
  bad.canonical_box = Box3d({1, 1, 1}, {0, 0, 0});
  EXPECT_NE(ImportGarmentMesh(dir + "/big.obj", bad).status().message().find("canonical_box"),
            std::string::npos);
}

}  // namespace
}  // namespace vrg
