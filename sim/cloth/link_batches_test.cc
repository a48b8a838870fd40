#include "sim/cloth/link_batches.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

namespace vrg {
namespace {

using Links = std::vector<std::array<int32_t, 2>>;

// A triangulated n x n grid: its edges and the pairs at graph distance 2 (as Bullet's bending
// constraints at distance 2), shuffled with a fixed seed as randomizeConstraints() does.
Links GridLinks(int n, uint32_t seed) {
  std::set<std::array<int32_t, 2>> edges;
  auto add = [&](int a, int b) { edges.insert({std::min(a, b), std::max(a, b)}); };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int i = y * n + x;
      if (x + 1 < n) add(i, i + 1);
      if (y + 1 < n) add(i, i + n);
      if (x + 1 < n && y + 1 < n) add(i, i + n + 1);
    }
  }
  std::vector<std::vector<int32_t>> adjacent(static_cast<size_t>(n * n));
  for (const auto& e : edges) {
    adjacent[e[0]].push_back(e[1]);
    adjacent[e[1]].push_back(e[0]);
  }
  std::set<std::array<int32_t, 2>> all = edges;
  for (int i = 0; i < n * n; ++i) {
    for (int j : adjacent[i]) {
      for (int k : adjacent[j]) {
        if (k == i) continue;
        const std::array<int32_t, 2> e{std::min(i, k), std::max(i, k)};
        if (!edges.count(e)) all.insert(e);
      }
    }
  }
  Links links(all.begin(), all.end());
  std::mt19937 rng(seed);
  std::shuffle(links.begin(), links.end(), rng);
  return links;
}

struct Cloth {
  std::vector<std::array<float, 4>> x;  // x, y, z, w
  std::vector<float> im;
};

// A grid of spacing 1 cm jittered by up to 3 mm, with w set to a marker the solve must keep.
Cloth JitteredGrid(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.003f, 0.003f);
  Cloth c;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      c.x.push_back({0.01f * x + jitter(rng), jitter(rng), 0.01f * y + jitter(rng), 7.0f + x});
      c.im.push_back(x == 0 && y == 0 ? 0.0f : 1.0f / (0.001f + 0.0001f * (x % 3)));
    }
  }
  return c;
}

// Rest length squared of every link in the unjittered grid.
std::vector<float> RestLength2(const Links& links, int n) {
  std::vector<float> c1;
  for (const auto& l : links) {
    const float dx = 0.01f * (l[1] % n - l[0] % n), dz = 0.01f * (l[1] / n - l[0] / n);
    c1.push_back(dx * dx + dz * dz);
  }
  return c1;
}

void FillLanes(const LinkBatchOrder& order, const Links& links, const std::vector<float>& c1,
               const std::vector<float>& stiffness, Cloth* c, LinkLanes* lanes) {
  lanes->Reset(order.link.size());
  for (size_t i = 0; i < order.link.size(); ++i) {
    const int32_t k = order.link[i];
    if (k < 0) continue;
    const auto& l = links[k];
    lanes->a[i] = c->x[l[0]].data();
    lanes->b[i] = c->x[l[1]].data();
    lanes->ima[i] = c->im[l[0]];
    lanes->imb[i] = c->im[l[1]];
    lanes->c0[i] = (c->im[l[0]] + c->im[l[1]]) / stiffness[k];
    lanes->c1[i] = c1[k];
  }
}

TEST(LinkBatchesTest, EveryLinkOnceAndNoBatchOrColourSharesANode) {
  const int n = 20;
  const Links links = GridLinks(n, 1);
  const LinkBatchOrder order = BuildLinkBatchOrder(links, n * n);
  ASSERT_EQ(order.link.size() % kLinkLanes, 0u);
  std::vector<int> seen(links.size(), 0);
  for (int32_t k : order.link) {
    if (k >= 0) ++seen[k];
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  // Colours are runs of batches; within a run no node repeats. A new colour starts where a link's
  // node repeats, so count the runs: it must equal the number of colours.
  int runs = 0;
  std::set<int32_t> nodes_in_run;
  for (size_t b = 0; b < order.link.size(); b += kLinkLanes) {
    std::set<int32_t> nodes_in_batch;
    bool repeats = false;
    for (int l = 0; l < kLinkLanes; ++l) {
      const int32_t k = order.link[b + l];
      if (k < 0) continue;
      for (int32_t node : links[k]) {
        EXPECT_TRUE(nodes_in_batch.insert(node).second) << "batch " << b / kLinkLanes;
        repeats = repeats || nodes_in_run.count(node);
      }
    }
    if (runs == 0 || repeats) {
      ++runs;
      nodes_in_run.clear();
    }
    nodes_in_run.insert(nodes_in_batch.begin(), nodes_in_batch.end());
  }
  EXPECT_LE(runs, order.colors);
  // Greedy colouring needs at most 2 * max degree - 1 colours; the grid's interior nodes have
  // 6 edges and 12 distance-2 partners.
  EXPECT_LE(order.colors, 2 * 18 - 1);
  EXPECT_GE(order.colors, 18);
  // Padding stays small: fewer than a batch per colour.
  EXPECT_LE(order.link.size() - links.size(), static_cast<size_t>((kLinkLanes - 1) * order.colors));
}

// Every SIMD path (AVX falls back to SSE on a CPU without it) gives the same bits as Bullet's
// arithmetic one link at a time in lane order: results do not depend on the machine.
TEST(LinkBatchesTest, BatchedSweepEqualsOneLinkAtATimeInTheSameOrder) {
  const int n = 24;
  const Links links = GridLinks(n, 2);
  const std::vector<float> c1 = RestLength2(links, n);
  std::vector<float> stiffness(links.size());
  for (size_t k = 0; k < links.size(); ++k) stiffness[k] = k % 3 == 0 ? 0.2f : 0.95f;
  const LinkBatchOrder order = BuildLinkBatchOrder(links, n * n);

  Cloth sequential = JitteredGrid(n, 3);

  // Reference: Bullet's PSolve_Links arithmetic, one link at a time, in lane order.
  for (int sweep = 0; sweep < 5; ++sweep) {
    for (int32_t k : order.link) {
      if (k < 0) continue;
      float* a = sequential.x[links[k][0]].data();
      float* b = sequential.x[links[k][1]].data();
      const float ima = sequential.im[links[k][0]], imb = sequential.im[links[k][1]];
      const float c0 = (ima + imb) / stiffness[k];
      const float d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const float len2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
      if (!(c0 > 0 && c1[k] + len2 > FLT_EPSILON)) continue;
      const float kk = (c1[k] - len2) / (c0 * (c1[k] + len2));
      for (int i = 0; i < 3; ++i) {
        a[i] -= d[i] * (kk * ima);
        b[i] += d[i] * (kk * imb);
      }
    }
  }
  const Cloth start = JitteredGrid(n, 3);
  ASSERT_NE(std::memcmp(start.x.data(), sequential.x.data(), start.x.size() * 16), 0);
  for (LinkSimd simd :
       {LinkSimd::kAuto, LinkSimd::kAvx512, LinkSimd::kAvx, LinkSimd::kSse, LinkSimd::kScalar}) {
    SCOPED_TRACE(static_cast<int>(simd));
    Cloth batched = start;
    LinkLanes lanes;
    FillLanes(order, links, c1, stiffness, &batched, &lanes);
    for (int sweep = 0; sweep < 5; ++sweep) SolveLinkLanes(lanes, simd);
    ASSERT_EQ(batched.x.size(), sequential.x.size());
    EXPECT_EQ(std::memcmp(batched.x.data(), sequential.x.data(), batched.x.size() * 16), 0);
    // The pinned corner did not move and every w marker survived.
    EXPECT_EQ(std::memcmp(batched.x[0].data(), start.x[0].data(), 16), 0);
    for (size_t i = 0; i < batched.x.size(); ++i) ASSERT_EQ(batched.x[i][3], start.x[i][3]);
  }
}

TEST(LinkBatchesTest, SweepsRestoreRestLengthsAndSkipUnsolvableLinks) {
  const int n = 16;
  const Links links = GridLinks(n, 4);
  const std::vector<float> c1 = RestLength2(links, n);
  const std::vector<float> stiffness(links.size(), 1.0f);
  const LinkBatchOrder order = BuildLinkBatchOrder(links, n * n);
  Cloth c = JitteredGrid(n, 5);
  LinkLanes lanes;
  FillLanes(order, links, c1, stiffness, &c, &lanes);
  auto worst_strain = [&] {
    double worst = 0;
    for (size_t k = 0; k < links.size(); ++k) {
      const float* a = c.x[links[k][0]].data();
      const float* b = c.x[links[k][1]].data();
      const double len = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                   (b[2] - a[2]) * (b[2] - a[2]));
      worst = std::max(worst, std::abs(len / std::sqrt(c1[k]) - 1));
    }
    return worst;
  };
  const double before = worst_strain();
  EXPECT_GT(before, 0.3);  // 3 mm jitter on 1 cm links
  for (int sweep = 0; sweep < 200; ++sweep) SolveLinkLanes(lanes);
  EXPECT_LT(worst_strain(), 0.01);

  // A link between two pinned nodes (c0 = 0) and a link of zero length and zero rest length are
  // skipped, as Bullet skips them: nothing moves and nothing becomes NaN.
  alignas(16) float p[4][4] = {{0, 0, 0, 1}, {0.5f, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}};
  LinkLanes odd;
  odd.Reset(kLinkLanes);
  odd.a[0] = p[0];
  odd.b[0] = p[1];
  odd.a[1] = p[2];
  odd.b[1] = p[3];
  odd.c0[1] = 2;
  odd.c1[0] = 0.01f;
  odd.ima[1] = odd.imb[1] = 1;
  SolveLinkLanes(odd);
  EXPECT_EQ(p[1][0], 0.5f);
  EXPECT_EQ(p[2][0], 1.0f);
  EXPECT_EQ(p[3][2], 1.0f);
}

}  // namespace
}  // namespace vrg
