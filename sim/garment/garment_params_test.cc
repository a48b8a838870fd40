#include "sim/garment/garment_params.h"

#include <gtest/gtest.h>

namespace vrg {
namespace {

TEST(GarmentParamsTest, EverySampleIsInRangeAndDeterministic) {
  for (Category c : AllCategories()) {
    for (uint64_t seed = 0; seed < 200; ++seed) {
      auto p = SampleParams(c, seed);
      ASSERT_TRUE(p.ok()) << p.status().ToString();
      EXPECT_EQ(p->size(), ParamSpecs(c).size());
      for (const ParamSpec& s : ParamSpecs(c)) {
        ASSERT_TRUE(p->count(s.name)) << s.name;
        EXPECT_GE(p->at(s.name), s.min) << CategoryName(c) << " " << s.name;
        EXPECT_LE(p->at(s.name), s.max) << CategoryName(c) << " " << s.name;
      }
      EXPECT_EQ(*p, *SampleParams(c, seed));
    }
  }
}

TEST(GarmentParamsTest, SeedsAndCategoriesGiveDifferentShapes) {
  EXPECT_NE(*SampleParams(Category::kSkirt, 1), *SampleParams(Category::kSkirt, 2));
  // Same seed, other category: independent streams (compare a shared parameter name).
  EXPECT_NE(SampleParams(Category::kTshirt, 5)->at("length"),
            SampleParams(Category::kTop, 5)->at("length"));
}

TEST(GarmentParamsTest, TshirtsComeWithShortAndLongSleeves) {
  int long_sleeves = 0, n = 200;
  for (uint64_t seed = 0; seed < static_cast<uint64_t>(n); ++seed) {
    const GarmentParams p = *SampleParams(Category::kTshirt, seed);
    const bool is_long = p.at("long_sleeve") == 1;
    long_sleeves += is_long;
    if (is_long) {
      EXPECT_GE(p.at("sleeve_length"), 0.50);
      EXPECT_LE(p.at("cuff_ratio"), 0.62);
    } else {
      EXPECT_LE(p.at("sleeve_length"), 0.26);
      EXPECT_GE(p.at("cuff_ratio"), 0.72);
    }
  }
  EXPECT_GT(long_sleeves, n / 4);
  EXPECT_LT(long_sleeves, 3 * n / 4);
}

TEST(GarmentParamsTest, OverrideChangesOnlyThatParameter) {
  const GarmentParams base = *SampleParams(Category::kTrousers, 9);
  const GarmentParams changed = *SampleParams(Category::kTrousers, 9, {{"rise", 0.3}});
  EXPECT_EQ(changed.at("rise"), 0.3);
  for (const auto& [name, value] : base) {
    if (name != "rise") {
      EXPECT_EQ(changed.at(name), value) << name;
    }
  }
  // A Tshirt sleeve length implies the sleeve type.
  const GarmentParams tee = *SampleParams(Category::kTshirt, 3, {{"sleeve_length", 0.6}});
  EXPECT_EQ(tee.at("long_sleeve"), 1);
  EXPECT_LE(tee.at("cuff_ratio"), 0.62);
}

TEST(GarmentParamsTest, BadOverridesNameTheParameter) {
  auto unknown = SampleParams(Category::kSkirt, 0, {{"sleeve_length", 0.2}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown Skirt parameter 'sleeve_length'"),
            std::string::npos);
  EXPECT_NE(unknown.status().message().find("flare"), std::string::npos) << "lists known names";
  auto range = SampleParams(Category::kSkirt, 0, {{"flare", 80}});
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.status().message().find("'flare': must be in [4, 22], got 80"), std::string::npos)
      << range.status().message();
  auto flag = SampleParams(Category::kTshirt, 0, {{"long_sleeve", 0.5}});
  EXPECT_FALSE(flag.ok());
}

TEST(GarmentParamsTest, ParsesAssignments) {
  GarmentParams p;
  EXPECT_TRUE(ParseParamAssignment("flare=12.5", &p).ok());
  EXPECT_EQ(p.at("flare"), 12.5);
  EXPECT_FALSE(ParseParamAssignment("flare", &p).ok());
  EXPECT_FALSE(ParseParamAssignment("=3", &p).ok());
  EXPECT_FALSE(ParseParamAssignment("flare=abc", &p).ok());
  EXPECT_FALSE(ParseParamAssignment("flare=1x", &p).ok());
  EXPECT_FALSE(ParseParamAssignment("flare=nan", &p).ok());
}

}  // namespace
}  // namespace vrg
