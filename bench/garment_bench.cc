// Garment generation cost per category and its parts. The baseline in every ratio is
// BM_RefineOnly (CGAL's constrained Delaunay refinement of the same Tshirt outline, measured in the
// same run), the irreducible core of the generator.
#include <benchmark/benchmark.h>

#include "sim/garment/garment_generator.h"
#include "sim/garment/garment_gltf.h"
#include "sim/garment/garment_outline.h"
#include "sim/garment/mesh_topology.h"
#include "sim/garment/pattern_mesher.h"
#include "sim/garment/worn_shape.h"

namespace vrg {
namespace {

void BM_RefineOnly(benchmark::State& state) {
  const GarmentParams p = *SampleParams(Category::kTshirt, 0);
  const Outline outline = BuildOutline(Category::kTshirt, p, 0.75 * 0.037);
  PatternMesherOptions o;
  o.max_edge_m = 0.037;
  o.smoothing_iterations = 0;
  for (auto _ : state) benchmark::DoNotOptimize(MeshPattern(outline, o));
}
BENCHMARK(BM_RefineOnly)->Unit(benchmark::kMillisecond);

void BM_MakeGarment(benchmark::State& state) {
  GarmentOptions o;
  o.category = static_cast<Category>(state.range(0));
  o.target_vertices = static_cast<int>(state.range(1));
  int64_t vertices = 0;
  for (auto _ : state) {
    auto g = MakeProceduralGarment(o);
    vertices = g->vertex_count();
    benchmark::DoNotOptimize(g);
  }
  state.SetLabel(std::string(CategoryName(o.category)) + " " + std::to_string(vertices) + " v");
}
BENCHMARK(BM_MakeGarment)
    ->ArgsProduct({{0, 1, 2, 3}, {2000}})
    ->Args({0, 8000})
    ->Unit(benchmark::kMillisecond);

void BM_WornShape(benchmark::State& state) {
  GarmentOptions o;
  o.target_vertices = static_cast<int>(state.range(0));
  const GarmentAsset g = *MakeProceduralGarment(o);
  WornShapeOptions w = o.worn;
  w.body_half_depth_m = BodyHalfDepth(g.category, g.params);
  for (auto _ : state) benchmark::DoNotOptimize(MakeWornShape(g.rest_positions, g.faces, w));
}
BENCHMARK(BM_WornShape)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);

void BM_EncodeGlb(benchmark::State& state) {
  const GarmentAsset g = *MakeProceduralGarment(GarmentOptions());
  for (auto _ : state) benchmark::DoNotOptimize(EncodeGarmentGlb(g));
}
BENCHMARK(BM_EncodeGlb)->Unit(benchmark::kMillisecond);

void BM_AnalyzeMesh(benchmark::State& state) {
  const GarmentAsset g = *MakeProceduralGarment(GarmentOptions());
  for (auto _ : state) benchmark::DoNotOptimize(AnalyzeMesh(g.rest_positions, g.faces));
}
BENCHMARK(BM_AnalyzeMesh)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vrg

BENCHMARK_MAIN();
