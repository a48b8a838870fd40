#include "core/random.h"

#include <gtest/gtest.h>

#include <set>

namespace vrg {
namespace {

TEST(RngTest, SameSeedSameSequenceOtherSeedOther) {
  Rng a(42), b(42), c(43);
  bool any_diff = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    any_diff |= x != c.NextU64();
  }
  EXPECT_TRUE(any_diff);
}

TEST(RngTest, SequenceIsPinned) {
  // The output sequence is part of the determinism contract: garments and recordings made from a
  // seed must not change when the toolchain changes. SplitMix64's first output for state 0 is the
  // published reference value.
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64(&state), 0xe220a8397b1dcdafULL);
  Rng a(7), b(7);
  EXPECT_EQ(a.Fork(3).NextU64(), b.Fork(3).NextU64());
  EXPECT_NE(a.Fork(3).NextU64(), a.Fork(4).NextU64());
}

TEST(RngTest, UniformStaysInRangeAndCoversIt) {
  Rng rng(1);
  double lo = 1, hi = 0, sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_LT(lo, 0.001);
  EXPECT_GT(hi, 0.999);
  EXPECT_NEAR(sum / n, 0.5, 0.01);
}

TEST(RngTest, UniformIntHitsEveryValue) {
  Rng rng(5);
  std::set<uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t v = rng.UniformInt(7);
    ASSERT_LT(v, 7u);
    seen.insert(v);
  }
  EXPECT_EQ(seen.size(), 7u);
}

}  // namespace
}  // namespace vrg
