// One Gauss-Seidel sweep over the distance links of the default 2,000-vertex Tshirt (its edges and
// the node pairs at graph distance 2, as Bullet's bending constraints at distance 2), the position
// solve that takes most of Bullet's substep. Baseline: Bullet's PSolve_Links arithmetic, one link
// at a time in a shuffled order (as after randomizeConstraints), measured in the same run. Then
// the batched sweep (sim/cloth/link_batches.h) on nodes laid out as Bullet's (256-byte
// btSoftBody::Node, position at offset 16: what the simulator runs) and on packed 16-byte
// positions.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cfloat>
#include <cstdlib>
#include <random>
#include <set>

#include "sim/cloth/link_batches.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

struct Fixture {
  std::vector<std::array<int32_t, 2>> links;
  std::vector<float> c0, c1;
  std::vector<Vec3f> rest;
};

const Fixture& GetFixture() {
  static Fixture* fixture = [] {
    GarmentOptions o;
    o.category = Category::kTshirt;
    StatusOr<GarmentAsset> g = MakeProceduralGarment(o);
    if (!g.ok()) std::abort();
    auto* f = new Fixture;
    f->rest = g->rest_positions;
    std::set<std::array<int32_t, 2>> edges;
    for (const auto& t : g->faces) {
      for (int i = 0; i < 3; ++i) {
        const int32_t a = t[i], b = t[(i + 1) % 3];
        edges.insert({std::min(a, b), std::max(a, b)});
      }
    }
    std::vector<std::vector<int32_t>> adjacent(f->rest.size());
    for (const auto& e : edges) {
      adjacent[e[0]].push_back(e[1]);
      adjacent[e[1]].push_back(e[0]);
    }
    std::set<std::array<int32_t, 2>> all = edges;
    for (size_t i = 0; i < adjacent.size(); ++i) {
      for (int32_t j : adjacent[i]) {
        for (int32_t k : adjacent[j]) {
          const std::array<int32_t, 2> e{std::min<int32_t>(i, k), std::max<int32_t>(i, k)};
          if (k != static_cast<int32_t>(i) && !edges.count(e)) all.insert(e);
        }
      }
    }
    f->links.assign(all.begin(), all.end());
    std::mt19937 rng(1);
    std::shuffle(f->links.begin(), f->links.end(), rng);
    const float im = 1.0f / (0.25f / static_cast<float>(f->rest.size()));
    for (const auto& l : f->links) {
      const Vec3f d = f->rest[l[1]] - f->rest[l[0]];
      f->c0.push_back((im + im) / (edges.count(l) ? 0.95f : 0.2f));
      f->c1.push_back(d.x * d.x + d.y * d.y + d.z * d.z);
    }
    return f;
  }();
  return *fixture;
}

// Node positions (x, y, z, w) every `stride` floats, jittered by up to 2 mm off the rest pose.
std::vector<float> Nodes(const Fixture& f, size_t stride) {
  std::vector<float> x(f.rest.size() * stride + 4, 0.0f);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> jitter(-0.002f, 0.002f);
  for (size_t i = 0; i < f.rest.size(); ++i) {
    x[i * stride] = f.rest[i].x + jitter(rng);
    x[i * stride + 1] = f.rest[i].y + jitter(rng);
    x[i * stride + 2] = f.rest[i].z + jitter(rng);
  }
  return x;
}

constexpr size_t kBulletStride = 256 / sizeof(float);

void BM_OneLinkAtATime(benchmark::State& state) {
  const Fixture& f = GetFixture();
  std::vector<float> x = Nodes(f, kBulletStride);
  const float im = 1.0f / (0.25f / static_cast<float>(f.rest.size()));
  for (auto _ : state) {
    for (size_t k = 0; k < f.links.size(); ++k) {
      float* a = &x[f.links[k][0] * kBulletStride];
      float* b = &x[f.links[k][1] * kBulletStride];
      const float d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const float len2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
      if (f.c0[k] > 0 && f.c1[k] + len2 > FLT_EPSILON) {
        const float kk = (f.c1[k] - len2) / (f.c0[k] * (f.c1[k] + len2));
        for (int i = 0; i < 3; ++i) {
          a[i] -= d[i] * (kk * im);
          b[i] += d[i] * (kk * im);
        }
      }
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["links"] = static_cast<double>(f.links.size());
  state.counters["links"] = static_cast<double>(f.links.size());
}
BENCHMARK(BM_OneLinkAtATime);

void BM_BatchedSweep(benchmark::State& state) {
  const size_t stride = state.range(0) == 0 ? kBulletStride : 4;
  const Fixture& f = GetFixture();
  std::vector<float> x = Nodes(f, stride);
  const float im = 1.0f / (0.25f / static_cast<float>(f.rest.size()));
  const LinkBatchOrder order = BuildLinkBatchOrder(f.links, static_cast<int>(f.rest.size()));
  LinkLanes lanes;
  lanes.Reset(order.link.size());
  for (size_t i = 0; i < order.link.size(); ++i) {
    const int32_t k = order.link[i];
    if (k < 0) continue;
    lanes.a[i] = &x[f.links[k][0] * stride];
    lanes.b[i] = &x[f.links[k][1] * stride];
    lanes.c0[i] = f.c0[k];
    lanes.c1[i] = f.c1[k];
    lanes.ima[i] = lanes.imb[i] = im;
  }
  for (auto _ : state) {
    SolveLinkLanes(lanes);
    benchmark::DoNotOptimize(x.data());
  }
  state.SetLabel(state.range(0) == 0 ? "Bullet's node layout" : "packed positions");
  state.counters["colors"] = order.colors;
  state.counters["links"] = static_cast<double>(f.links.size());
}
BENCHMARK(BM_BatchedSweep)->Arg(0)->Arg(1);

}  // namespace
}  // namespace vrg

BENCHMARK_MAIN();
