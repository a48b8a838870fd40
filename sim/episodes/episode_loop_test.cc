#include "sim/episodes/episode_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "core/time.h"
#include "sim/cloth/hand_model.h"
#include "sim/episodes/volunteer.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

SimModel SmallTshirt() {
  GarmentOptions g;
  g.category = Category::kTshirt;
  g.target_vertices = 400;
  return *CompileSimModel(*MakeProceduralGarment(g), DefaultClothSimOptions(Category::kTshirt));
}

// A scripted episode of a 400-vertex garment with the task's simulator defaults.
VolunteerOptions SmallEpisode(Task task, Category category) {
  VolunteerOptions o;
  o.task = task;
  o.garment.category = category;
  o.garment.target_vertices = 400;
  o.sim = DefaultEpisodeSimOptions(category, task);
  return o;
}

// Lowers the right hand onto a vertex, pinches and lifts: phases at the start and at the pinch,
// then ends after `substeps`.
class PinchPilot : public Pilot {
 public:
  PinchPilot(int64_t substeps, Vec3d target) : substeps_(substeps), target_(target) {}
  StatusOr<PilotTurn> Next(const ClothState& state) override {
    PilotTurn turn;
    seen_substeps.push_back(state.substeps());
    if (k_ == 0) turn.phases.push_back("reach");
    if (k_ == substeps_ / 2) turn.phases.push_back("pinch");
    if (k_ == substeps_) {
      turn.phases.push_back("done");
      turn.end = true;
      return turn;
    }
    const double u = static_cast<double>(k_) / static_cast<double>(substeps_);
    Rigid3d wrist;
    wrist.translation =
        target_ + Vec3d(0, u < 0.5 ? 0.01 : 0.01 + 0.3 * (u - 0.5), 0) - PinchPointInWrist();
    turn.hands[1] =
        MakeScriptedHand(HandSide::kRight, wrist, u < 0.5 ? 0.07 : 0.005, state.time_ns());
    ++k_;
    return turn;
  }
  void Finish(const ClothState& state, EpisodeResult* r) override {
    finished = true;
    r->key_frame_names.push_back("end");
    r->key_frames.push_back(state.positions());
  }
  std::vector<int64_t> seen_substeps;
  bool finished = false;

 private:
  int64_t k_ = 0;
  const int64_t substeps_;
  const Vec3d target_;
};

// Counts what the loop hands the runner.
class CountingRunner : public SubstepRunner {
 public:
  Status Begin(const SimModel&, const ClothState& state) override {
    begun_at = state.substeps();
    return Status::Ok();
  }
  Status Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                 ClothState* state) override {
    ++substeps;
    if (fail_at >= 0 && substeps == fail_at) return Status::IoError("disk full");
    return Step(model, hands, state);
  }
  void Phase(const std::string& name, int64_t time_ns) override {
    phases.emplace_back(name, time_ns);
  }
  Status End(const SimModel&, const ClothState&, const EpisodeResult& result) override {
    ended_with_events = static_cast<int64_t>(result.events.size());
    return Status::Ok();
  }
  int64_t begun_at = -1, substeps = 0, fail_at = -1, ended_with_events = -1;
  std::vector<std::pair<std::string, int64_t>> phases;
};

TEST(EpisodeLoop, RunsThePilotTurnByTurnAndScoresTheEpisode) {
  const SimModel model = SmallTshirt();
  std::unique_ptr<ClothState> state = ClothState::Create(model, FlatOnTable(model, 0.002)).value();
  const Vec3d target = state->positions()[model.rest.size() / 2];
  PinchPilot pilot(240, target);
  CountingRunner runner;
  EpisodeResult r;
  r.task = Task::kFlattening;
  StatusOr<EpisodeResult> result =
      RunEpisodeLoop(model, state.get(), &pilot, &runner, MonotonicNowNs(), std::move(r));
  ASSERT_TRUE(result.ok()) << result.status().ToString();

  EXPECT_EQ(runner.begun_at, 0);
  EXPECT_EQ(runner.substeps, 240);
  EXPECT_EQ(state->substeps(), 240);
  // The pilot saw the cloth before every substep, and once more when it ended the episode.
  ASSERT_EQ(pilot.seen_substeps.size(), 241u);
  for (size_t k = 0; k < pilot.seen_substeps.size(); ++k) EXPECT_EQ(pilot.seen_substeps[k], k);
  // Phases reach the runner at the simulated time they begin.
  ASSERT_EQ(runner.phases.size(), 3u);
  EXPECT_EQ(runner.phases[0], std::make_pair(std::string("reach"), int64_t{0}));
  EXPECT_EQ(runner.phases[1].first, "pinch");
  EXPECT_EQ(runner.phases[1].second, SecondsToNs(120 * model.options.substep_s));
  EXPECT_EQ(runner.phases[2].first, "done");
  EXPECT_EQ(runner.phases[2].second, state->time_ns());

  EXPECT_EQ(result->task, Task::kFlattening) << "what the caller knew is kept";
  EXPECT_DOUBLE_EQ(result->sim_s, NsToSeconds(state->time_ns()));
  EXPECT_TRUE(pilot.finished);
  ASSERT_EQ(result->key_frame_names, std::vector<std::string>{"end"});
  EXPECT_EQ(result->key_frame_coverage.size(), 1u) << "the metrics cover the pilot's key frames";
  // The pinch's grasp is an event drained from the cloth into the result, and the runner's End
  // sees the finished result.
  ASSERT_GE(result->events.size(), 1u);
  EXPECT_EQ(result->events[0].type, SimEventType::kGrasp);
  EXPECT_TRUE(state->events().empty());
  EXPECT_EQ(runner.ended_with_events, static_cast<int64_t>(result->events.size()));
  EXPECT_GT(result->timing.total_ms_p50, 0);
  // The cloth's intersecting edges, counted every 40 ms of simulated time (25 times in 1 s) and
  // at the end, which the statistics hold too.
  EXPECT_EQ(result->intersections.frames, 26);
  EXPECT_EQ(result->intersections.final_edges, result->stats.intersecting_edges);
  EXPECT_EQ(result->stats.intersecting_edges,
            CountSelfIntersections(model.garment.faces, state->positions()).intersecting_edges);
}

TEST(EpisodeLoop, ARunnerErrorEndsTheEpisodeWithIt) {
  const SimModel model = SmallTshirt();
  std::unique_ptr<ClothState> state = ClothState::Create(model, FlatOnTable(model, 0.002)).value();
  PinchPilot pilot(240, state->positions()[0]);
  CountingRunner runner;
  runner.fail_at = 17;
  StatusOr<EpisodeResult> result =
      RunEpisodeLoop(model, state.get(), &pilot, &runner, MonotonicNowNs(), EpisodeResult());
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "disk full");
  EXPECT_FALSE(pilot.finished);
  EXPECT_EQ(runner.ended_with_events, -1) << "no End after a failed substep";
}

// The scripted volunteer is a pilot like any other: a failing runner stops its script midway (its
// coroutine is cancelled and joined, not left running), and a fresh run of the same options is
// unaffected.
TEST(EpisodeLoop, TheScriptedVolunteerStopsCleanlyMidway) {
  const VolunteerOptions o = SmallEpisode(Task::kFolding, Category::kSkirt);
  CountingRunner failing;
  failing.fail_at = 500;
  StatusOr<EpisodeResult> stopped = RunEpisode(o, &failing);
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.status().message(), "disk full");
  EXPECT_EQ(failing.substeps, 500);

  CountingRunner counting;
  StatusOr<EpisodeResult> full = RunEpisode(o, &counting);
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  EXPECT_EQ(counting.substeps, std::llround(full->sim_s / o.sim.substep_s));
  ASSERT_GE(counting.phases.size(), 4u);  // settle, two folds, done
  EXPECT_EQ(counting.phases.front().first, "settle");
  EXPECT_EQ(counting.phases.back().first, "done");
  EXPECT_EQ(full->folds.size(), 2u);
  EXPECT_EQ(full->key_frame_names.front(), "start");
}

// On cloth as the simulator leaves it (a flung and dropped garment, layers on layers), the grid's
// count equals testing every edge against every triangle.
TEST(EpisodeLoop, TheIntersectionCountMatchesBruteForceOnSimulatedCloth) {
  const VolunteerOptions o = SmallEpisode(Task::kFlattening, Category::kTshirt);
  StatusOr<EpisodeResult> r = RunEpisode(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const SimModel model = *CompileSimModel(*MakeProceduralGarment(o.garment), o.sim);
  SelfIntersectionCounter counter(model.garment.faces);
  int64_t any = 0;
  for (const std::vector<Vec3d>& x : r->key_frames) {
    const SelfIntersection fast = counter.Count(x), brute = counter.CountBruteForce(x);
    EXPECT_EQ(fast.intersecting_edges, brute.intersecting_edges);
    EXPECT_EQ(fast.pairs, brute.pairs);
    any += fast.intersecting_edges > 0;
  }
  EXPECT_GT(r->key_frames.size(), 1u);
  EXPECT_GT(r->intersections.frames, 25);
  EXPECT_LE(r->intersections.frames_with_any, r->intersections.frames);
  EXPECT_GE(r->intersections.max_edges, r->intersections.final_edges);
}

TEST(EpisodeLoop, ContinuousCollisionsKeepEveryFrameFreeOfSelfIntersections) {
  for (Task task : {Task::kFlattening, Task::kFolding}) {
    VolunteerOptions o = SmallEpisode(task, Category::kTshirt);
    StatusOr<EpisodeResult> without = RunEpisode(o);
    ASSERT_TRUE(without.ok()) << without.status().ToString();
    EXPECT_GT(without->intersections.frames_with_any, 0) << "the proximity pass alone lets it";
    o.sim.self_collision_ccd = true;
    StatusOr<EpisodeResult> with = RunEpisode(o);
    ASSERT_TRUE(with.ok()) << with.status().ToString();
    EXPECT_GT(with->intersections.frames, 25);
    EXPECT_EQ(with->intersections.frames_with_any, 0) << TaskName(task);
    EXPECT_EQ(with->warnings.unresolved_collisions, 0);
    const auto& flags = with->sanity_flags;
    EXPECT_EQ(std::find(flags.begin(), flags.end(), "self_intersection"), flags.end());
  }
}

}  // namespace
}  // namespace vrg
