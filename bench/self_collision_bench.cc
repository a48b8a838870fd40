// One self-collision pass (sim/cloth/self_collision.h) alone, on two cloth states made by the
// simulator: "flat" (a Tshirt settled on the table: two layers in resting contact) and "pile" (the
// same Tshirt collapsed into a heap). Baseline: the pass that rebuilds the hash and candidate list
// every time (skin 0), measured in the same run; "reused" is the pass with the default skin while
// no vertex has moved (a resting garment), "jitter" the same with every vertex moved by up to a
// quarter of the skin (still within the list's validity), "rebuild" a pass that builds the list
// with the default skin (what a slowly moving garment pays every few passes; a fast one gets the
// baseline). Each runs with the bucket scan testing one box at a time (scalar) and 8 per
// instruction (AVX2, the default where the CPU has it; skipped where it does not), and, with the
// AVX2 scan, also with the narrow phase's rejects one pair at a time instead of batched (the
// default). Passes here run back to back on warm caches; in the simulator Bullet's step runs
// between two passes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "sim/cloth/scenarios.h"
#include "sim/cloth/self_collision.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

struct Fixture {
  SimModel model;
  std::vector<Vec3d> positions;
};

const Fixture& GetFixture(Scenario scenario) {
  static std::map<Scenario, Fixture>* cache = new std::map<Scenario, Fixture>();
  auto it = cache->find(scenario);
  if (it != cache->end()) return it->second;
  ScenarioOptions o;
  o.scenario = scenario;
  o.garment.category = Category::kTshirt;
  o.sim = DefaultClothSimOptions(Category::kTshirt);
  o.seconds = 2;
  StatusOr<ScenarioResult> r = RunScenario(o);
  StatusOr<GarmentAsset> garment = MakeProceduralGarment(o.garment);
  if (!r.ok() || !garment.ok()) std::abort();
  StatusOr<SimModel> model = CompileSimModel(std::move(*garment), o.sim);
  if (!model.ok()) std::abort();
  return cache->emplace(scenario, Fixture{std::move(*model), r->final_positions}).first->second;
}

enum Mode { kBaseline = 0, kReused = 1, kJitter = 2, kRebuild = 3 };

void BM_SelfCollisionPass(benchmark::State& state) {
  const Scenario scenario = state.range(0) == 0 ? Scenario::kDrop : Scenario::kPile;
  const Mode mode = static_cast<Mode>(state.range(1));
  const auto scan = static_cast<SelfCollision::Scan>(state.range(2));
  const bool batched = state.range(3) != 0;
  const Fixture& f = GetFixture(scenario);
  const SimModel& m = f.model;
  const ClothSimOptions& o = m.options;
  const double skin = mode == kBaseline ? 0.0 : o.self_collision_skin_m;
  auto make = [&] {
    auto sc = std::make_unique<SelfCollision>(m.rest, m.garment.faces, m.vertex_side, m.mean_edge_m,
                                              o.self_collision_thickness_m, skin);
    sc->BatchRejects(batched);
    return sc->UseScan(scan) ? std::move(sc) : nullptr;
  };
  std::unique_ptr<SelfCollision> pass = make();
  if (!pass) {
    state.SkipWithError("this CPU lacks that scan");
    return;
  }
  const std::vector<double> inv_mass(m.rest.size(), 1.0);
  std::vector<Vec3d> jittered = f.positions;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Vec3d& p : jittered) p += Vec3d(u(rng), u(rng), u(rng)) * (0.25 * skin / std::sqrt(3.0));
  std::vector<Vec3d> x, v(m.rest.size());
  int64_t listed = 0, corrections = 0, rebuilt = 0;
  for (auto _ : state) {
    state.PauseTiming();
    x = (mode == kJitter) ? jittered : f.positions;
    std::fill(v.begin(), v.end(), Vec3d(0, 0, 0));
    if (mode == kRebuild) pass = make();  // a fresh pass builds its list with the skin
    state.ResumeTiming();
    const SelfCollisionStats s =
        pass->Resolve(o.self_collision_thickness_m, o.self_collision_rest_exclusion,
                      o.self_collision_friction, inv_mass.data(), x.data(), v.data());
    listed = s.listed_pairs;
    corrections = s.corrections;
    rebuilt += s.rebuilt;
  }
  state.counters["listed"] = static_cast<double>(listed);
  state.counters["corrections"] = static_cast<double>(corrections);
  state.counters["rebuilt_fraction"] =
      benchmark::Counter(static_cast<double>(rebuilt), benchmark::Counter::kAvgIterations);
  static const char* kModes[] = {"baseline (rebuild every pass, skin 0)", "reused", "jitter",
                                 "rebuild (default skin)"};
  static const char* kScans[] = {"scalar scan", "AVX2 scan"};
  state.SetLabel(std::string(scenario == Scenario::kDrop ? "flat " : "pile ") + kModes[mode] +
                 ", " + kScans[static_cast<int>(pass->scan())] +
                 (batched ? "" : ", rejects one pair at a time"));
}
BENCHMARK(BM_SelfCollisionPass)
    ->ArgsProduct({{0, 1}, {kBaseline, kReused, kJitter, kRebuild}, {0, 1}, {1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SelfCollisionPass)
    ->ArgsProduct({{0, 1}, {kBaseline, kReused, kJitter, kRebuild}, {1}, {0}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vrg

BENCHMARK_MAIN();
