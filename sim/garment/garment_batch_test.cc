#include "sim/garment/garment_batch.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/file_util.h"
#include "core/test_util.h"
#include "sim/garment/garment_gltf.h"

namespace vrg {
namespace {

GarmentBatchOptions Options(const std::string& dir) {
  GarmentBatchOptions o;
  o.categories = {Category::kSkirt, Category::kTop};
  o.seed_begin = 3;
  o.seed_end = 6;
  o.garment.target_vertices = 600;
  o.out_dir = dir;
  return o;
}

ProgressReporter::Options Quiet() {
  ProgressReporter::Options p;
  p.mode = ProgressReporter::Mode::kQuiet;
  return p;
}

TEST(GarmentBatchTest, WritesEveryGarmentAndAManifest) {
  const std::string dir = testing::ScratchDir("batch");
  std::ostringstream log;
  ProgressReporter::Options p;
  p.mode = ProgressReporter::Mode::kLines;
  p.out = &log;
  auto r = RunGarmentBatch(Options(dir), p);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->made, 6);
  EXPECT_EQ(r->skipped, 0);
  EXPECT_NE(log.str().find("6/6 garments"), std::string::npos) << log.str();
  const auto manifest = nlohmann::json::parse(*ReadFileToString(r->manifest_path));
  ASSERT_EQ(manifest["garments"].size(), 6u);
  for (const auto& entry : manifest["garments"]) {
    auto g = ReadGarmentGlb(dir + "/" + entry["file"].get<std::string>());
    ASSERT_TRUE(g.ok()) << g.status().ToString();
    EXPECT_EQ(CategoryName(g->category), entry["category"].get<std::string>());
    EXPECT_EQ(*g->seed, entry["seed"].get<uint64_t>());
    EXPECT_EQ(g->vertex_count(), entry["vertex_count"].get<int64_t>());
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/Skirt_000003.glb"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/Top_000005.glb"));
}

TEST(GarmentBatchTest, ResumesAfterAnInterruptionWithIdenticalFiles) {
  const std::string dir = testing::ScratchDir("batch_resume");
  ASSERT_TRUE(RunGarmentBatch(Options(dir), Quiet()).ok());
  const std::string first = *ReadFileToString(dir + "/Top_000004.glb");
  // Simulate a batch killed part-way: two garments and the manifest never got written, and a
  // stray temporary file is left behind.
  std::filesystem::remove(dir + "/Top_000004.glb");
  std::filesystem::remove(dir + "/Top_000005.glb");
  std::filesystem::remove(dir + "/garments.json");
  testing::WriteText(dir + "/Top_000005.glb.tmp.123", "partial");
  auto r = RunGarmentBatch(Options(dir), Quiet());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->made, 2);
  EXPECT_EQ(r->skipped, 4);
  EXPECT_EQ(*ReadFileToString(dir + "/Top_000004.glb"), first);
  // A corrupt garment is made again rather than trusted.
  testing::WriteText(dir + "/Skirt_000003.glb", "garbage");
  r = RunGarmentBatch(Options(dir), Quiet());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->made, 1);
  EXPECT_TRUE(ReadGarmentGlb(dir + "/Skirt_000003.glb").ok());
}

TEST(GarmentBatchTest, RefusesADirectoryMadeWithOtherOptions) {
  const std::string dir = testing::ScratchDir("batch_other");
  ASSERT_TRUE(RunGarmentBatch(Options(dir), Quiet()).ok());
  GarmentBatchOptions other = Options(dir);
  other.garment.target_vertices = 700;
  auto r = RunGarmentBatch(other, Quiet());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("batch.json: this directory holds a batch made with other"),
            std::string::npos)
      << r.status().message();
  // Extending the seed range is fine and keeps what exists.
  GarmentBatchOptions more = Options(dir);
  more.seed_end = 7;
  auto extended = RunGarmentBatch(more, Quiet());
  ASSERT_TRUE(extended.ok()) << extended.status().ToString();
  EXPECT_EQ(extended->made, 2);
  EXPECT_EQ(extended->skipped, 6);
}

TEST(GarmentBatchTest, CheckNamesBadFields) {
  GarmentBatchOptions o = Options("x");
  o.categories = {Category::kTop, Category::kTop};
  EXPECT_NE(o.Check().message().find("GarmentBatchOptions.categories"), std::string::npos);
  o = Options("x");
  o.seed_end = o.seed_begin;
  EXPECT_NE(o.Check().message().find("GarmentBatchOptions.seed_end"), std::string::npos);
}

}  // namespace
}  // namespace vrg
