// Canned simulation scenarios: the quickest way to see the simulator work
// (`vrgarment simulate`), the fixtures of the simulator tests, and the benchmark workload.
//   drop  - the garment falls flat onto the table from 15 cm and settles;
//   pile  - the garment hangs upright 5 cm above the table and collapses into a heap;
//   lift  - the garment lies flat; the right hand comes down on a point, pinches, lifts it 40 cm,
//           holds, opens, and the garment falls back;
//   fling - the right hand lifts a shoulder 50 cm, flings it twice, lays it down and lets go
//           (the benchmark's workload).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/garment/garment_generator.h"
#include "sim/model/self_intersection.h"

namespace vrg {

enum class Scenario { kDrop, kPile, kLift, kFling };
const char* ScenarioName(Scenario s);
std::optional<Scenario> ParseScenario(const std::string& name);

struct ScenarioOptions {
  Scenario scenario = Scenario::kDrop;
  GarmentOptions garment;  // category, seed, vertex budget of the procedural garment
  ClothSimOptions sim;     // usually DefaultClothSimOptions(garment.category)
  double seconds = 3.0;    // simulated time; (0, 600]
  // How often the cloth's intersecting edges are counted (simulated s; 0: only at the end).
  double intersection_check_s = 0.04;
  Status Check() const;
};

struct ScenarioResult {
  ClothStats stats;  // at the end
  // Node speeds from displacement over the last 0.1 s (contact jitter cancels out, real motion
  // does not): 95th percentile and maximum over the nodes, m/s.
  double settled_speed_mps = 0;
  double settled_speed_max_mps = 0;
  // Top-down projected area at the end over that of the garment laid flat (episode_metrics.h).
  double coverage = 0;
  std::vector<SimEvent> events;      // grasp / release, in order
  std::vector<int32_t> grasped_ids;  // right hand's grip ids at the highest point of a lift
  double lifted_height_m = 0;        // lift: max height of the garment above the table while held
  int64_t substeps = 0;
  int64_t vertices = 0;
  SimWarnings warnings;
  SubstepTiming timing;
  double wall_s = 0;
  double realtime_factor = 0;  // simulated seconds per wall second
  std::vector<Vec3d> final_positions;
  // Intersecting edges every intersection_check_s, and the track over them and the end.
  std::vector<int64_t> intersecting_edges_per_frame;
  SelfIntersectionTrack intersections;
};

StatusOr<ScenarioResult> RunScenario(const ScenarioOptions& options);

}  // namespace vrg
