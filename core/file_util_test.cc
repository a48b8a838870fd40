#include "core/file_util.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace vrg {
namespace {

TEST(FileUtilTest, AtomicWriteThenRead) {
  const std::string dir = ::testing::TempDir() + "/vrg_file_util_test/sub";
  std::filesystem::remove_all(dir);
  const std::string path = dir + "/x.bin";
  const std::string data("a\0b\xff", 4);
  ASSERT_TRUE(WriteFileAtomic(path, data).ok());
  auto read = ReadFileToString(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(*read, data);
  // No temporary left behind.
  int entries = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1);
}

TEST(FileUtilTest, MissingFileIsNamed) {
  auto read = ReadFileToString("/nonexistent/garment.glb");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_NE(read.status().message().find("/nonexistent/garment.glb"), std::string::npos);
}

}  // namespace
}  // namespace vrg
