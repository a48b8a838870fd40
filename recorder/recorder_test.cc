#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "core/file_util.h"
#include "core/test_util.h"
#include "recorder/episode_recorder.h"
#include "recorder/replay.h"
#include "recording/recording_check.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

std::string Slurp(const std::string& path) { return ReadFileToString(path).value(); }

VolunteerOptions SmallFolding() {
  VolunteerOptions vo;
  vo.task = Task::kFolding;
  vo.garment.category = Category::kTop;
  vo.garment.seed = 4;
  vo.garment.target_vertices = 400;
  vo.sim = DefaultEpisodeSimOptions(Category::kTop, vo.task);
  return vo;
}

EpisodeRecorderOptions RecorderOptions(const std::string& path) {
  EpisodeRecorderOptions ro;
  ro.path = path;
  ro.episode_id = "folding_Top_000004";
  ro.task = "folding";
  ro.seed = 4;
  ro.wall_clock_unix_ns = 1'700'000'000'000'000'000LL;
  return ro;
}

struct Recorded {
  EpisodeResult result;
  int64_t frames = 0;
};

Recorded Record(const std::string& path) {
  EpisodeRecorder rec(RecorderOptions(path), nullptr);
  StatusOr<EpisodeResult> r = RunEpisode(SmallFolding(), &rec);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return {r.ok() ? *r : EpisodeResult{}, rec.frames()};
}

TEST(EpisodeRecorder, RecordsAReplayableEpisode) {
  const std::string dir = testing::ScratchDir("episode_recorder");
  const std::string path = dir + "/a.vrgrec";
  const Recorded rec = Record(path);

  StatusOr<CheckReport> check = CheckRecording(path);
  ASSERT_TRUE(check.ok()) << check.status().ToString();
  ASSERT_TRUE(check->ok()) << check->problems[0].message;
  auto reader = RecordingReader::Open(path);
  ASSERT_TRUE(reader.ok());
  const RecordingReader& r = **reader;
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.header().task, "folding");
  EXPECT_EQ(r.header().garment.category, Category::kTop);
  EXPECT_EQ(r.header().wall_clock_start, "2023-11-14T22:13:20Z");
  // 25 Hz over the simulated time, plus frame 0 and the final frame.
  const double expected = rec.result.sim_s * 25;
  EXPECT_NEAR(static_cast<double>(r.frames()), expected, 2.5);
  EXPECT_EQ(r.frames(), rec.frames);
  EXPECT_EQ(r.episode_metrics()["coverage_final"], rec.result.coverage_final);

  // Frame spacing: 40 ms to within one substep; grasped ids follow the events.
  int64_t last_ns = -1;
  bool saw_grip = false;
  int64_t grasp_events = 0;
  for (int64_t i = 0; i < r.frames(); ++i) {
    StatusOr<FrameRecord> f = r.ReadFrame(i);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    if (last_ns >= 0 && i + 1 < r.frames()) {
      EXPECT_NEAR(static_cast<double>(f->time_ns - last_ns), 40e6, 4.2e6) << "frame " << i;
    }
    last_ns = f->time_ns;
    for (const auto& ids : f->grip_vertex_ids) saw_grip |= ids[0] >= 0;
    const nlohmann::json ev = nlohmann::json::parse(f->events_json);
    for (const auto& e : ev) grasp_events += e["type"] == "grasp";
    EXPECT_TRUE(f->headset.valid);
  }
  EXPECT_TRUE(saw_grip);
  EXPECT_EQ(grasp_events, r.episode_metrics()["grasp_events"].get<int64_t>());
  EXPECT_GE(grasp_events, 4);  // two bimanual folds

  // Replay reproduces every frame bit for bit.
  StatusOr<ReplayReport> replay = ReplayRecording(path, nullptr, nullptr);
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  EXPECT_EQ(replay->frames, r.frames());
  EXPECT_TRUE(replay->bit_identical) << "first divergent frame " << replay->first_divergent_frame;
  EXPECT_EQ(replay->max_divergence_m, 0.0);

  // The same inputs and seed give a bit-identical file.
  const std::string path2 = dir + "/b.vrgrec";
  Record(path2);
  EXPECT_EQ(Slurp(path), Slurp(path2));

  // Replay as a pose source: re-recording the replay gives the same frames and inputs.
  const std::string path3 = dir + "/c.vrgrec";
  {
    EpisodeRecorder again(RecorderOptions(path3), nullptr);
    StatusOr<ReplayReport> rr = ReplayRecording(path, &again, nullptr);
    ASSERT_TRUE(rr.ok()) << rr.status().ToString();
    EXPECT_TRUE(rr->bit_identical);
  }
  auto r3 = RecordingReader::Open(path3);
  ASSERT_TRUE(r3.ok()) << r3.status().ToString();
  // The loop ends the re-recording like any episode: closed, with the replay's metrics and the
  // recording's own start coverage.
  EXPECT_TRUE((*r3)->complete());
  // The recording's last frame holds only the "done" phase event, at the substep of the frame
  // before it; a replay knows no phases, so its re-recording ends with that frame before it.
  const FrameRecord last = *r.ReadFrame(r.frames() - 1);
  EXPECT_EQ(last.substep, r.ReadFrame(r.frames() - 2)->substep);
  EXPECT_NE(last.events_json.find("\"done\""), std::string::npos) << last.events_json;
  EXPECT_EQ((*r3)->frames(), r.frames() - 1);
  EXPECT_EQ((*r3)->episode_metrics()["coverage_start"], r.episode_metrics()["coverage_start"]);
  EXPECT_EQ((*r3)->episode_metrics()["coverage_final"], r.episode_metrics()["coverage_final"]);
  for (int64_t i : {int64_t{0}, r.frames() / 2, r.frames() - 2}) {
    EXPECT_EQ((*r3)->ReadFrame(i)->positions, r.ReadFrame(i)->positions) << i;
  }
}

TEST(EpisodeRecorder, DivergenceIsReportedWhenTheFileDisagrees) {
  const std::string dir = testing::ScratchDir("episode_recorder_div");
  const std::string path = dir + "/a.vrgrec";
  // Record with a different simulator parameter than the header will claim: write the episode,
  // then replay it with the same file but a wrong position in one frame via recover's copy.
  Record(path);
  auto reader = RecordingReader::Open(path);
  ASSERT_TRUE(reader.ok());
  const uint64_t off = (*reader)->footer()["frame_offsets"][10].get<uint64_t>();
  // Rewrite frame 10 with a moved vertex, keeping a valid checksum.
  FrameRecord f = *(*reader)->ReadFrame(10);
  f.positions[0].y += 0.01f;
  std::string bytes = Slurp(path);
  std::string rec;
  AppendRecord(RecordType::kFrame, EncodeFrame(f), &rec);
  ASSERT_EQ(rec.size(), 16 + EncodeFrame(*(*reader)->ReadFrame(10)).size());
  bytes.replace(off, rec.size(), rec);
  const std::string bad = dir + "/moved.vrgrec";
  std::ofstream(bad, std::ios::binary) << bytes;
  StatusOr<ReplayReport> replay = ReplayRecording(bad, nullptr, nullptr);
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  EXPECT_FALSE(replay->bit_identical);
  EXPECT_EQ(replay->first_divergent_frame, 10);
  EXPECT_NEAR(replay->max_divergence_m, 0.01, 1e-4);
}

// A recovered recording that lost an input record: the replay stops at the first frame whose
// hands no input record gave, says between which bytes the records are missing, and the frames
// before it still replay bit for bit.
TEST(EpisodeRecorder, AReplayNamesLostInputRecordsInsteadOfBlamingTheBuild) {
  const std::string dir = testing::ScratchDir("episode_recorder_lost_input");
  const std::string path = dir + "/a.vrgrec";
  Record(path);
  auto reader = RecordingReader::Open(path);
  ASSERT_TRUE(reader.ok());
  // The input records' offsets, in file order; damage one in the middle.
  std::vector<uint64_t> inputs;
  RecordingReader::Cursor c = (*reader)->FirstRecord();
  for (;;) {
    auto rec = (*reader)->NextRecord(&c);
    ASSERT_TRUE(rec.ok());
    if (!*rec) break;
    if ((*rec)->input) inputs.push_back((*rec)->offset);
  }
  ASSERT_GT(inputs.size(), 20u);
  const uint64_t lost = inputs[inputs.size() / 2];
  std::string bytes = Slurp(path);
  bytes[lost + 20] ^= 0x5a;  // inside the payload: the CRC fails
  std::ofstream(dir + "/damaged.vrgrec", std::ios::binary) << bytes;
  ASSERT_TRUE(RecoverRecording(dir + "/damaged.vrgrec", dir + "/recovered.vrgrec").ok());
  StatusOr<ReplayReport> replay = ReplayRecording(dir + "/recovered.vrgrec", nullptr, nullptr);
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  EXPECT_GT(replay->missing_inputs_frame, 0);
  EXPECT_EQ(replay->frames, replay->missing_inputs_frame) << "stopped at that frame";
  EXPECT_TRUE(replay->bit_identical) << "the frames before it replay exactly";
  EXPECT_TRUE(replay->missing_inputs_in_source);
  EXPECT_EQ(replay->missing_inputs_from, lost) << "the damaged record's bytes in the source";
  EXPECT_GT(replay->missing_inputs_to, lost);
  // The original still replays whole.
  replay = ReplayRecording(path, nullptr, nullptr);
  ASSERT_TRUE(replay.ok());
  EXPECT_EQ(replay->missing_inputs_frame, -1);
  EXPECT_TRUE(replay->bit_identical);
}

TEST(EpisodeRecorder, RealTimePacingFollowsTheClock) {
  const std::string dir = testing::ScratchDir("episode_recorder_pace");
  FakeClock clock(5'000'000'000LL);
  EpisodeRecorderOptions ro = RecorderOptions(dir + "/a.vrgrec");
  ro.real_time = true;
  ro.monotonic_anchor_ns = clock.NowNs();
  EpisodeRecorder rec(ro, &clock);
  VolunteerOptions vo = SmallFolding();
  StatusOr<EpisodeResult> r = RunEpisode(vo, &rec);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // The session slept until each substep's due time: the clock advanced by the simulated time.
  EXPECT_NEAR(NsToSeconds(clock.NowNs() - 5'000'000'000LL), r->sim_s, 0.01);
  auto reader = RecordingReader::Open(dir + "/a.vrgrec");
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ((*reader)->header().monotonic_anchor_ns, 5'000'000'000LL);
  EXPECT_EQ((*reader)->ReadFrame(0)->time_ns, 5'000'000'000LL);
  // Without a clock, real-time recording is refused.
  EpisodeRecorderOptions bad = RecorderOptions(dir + "/b.vrgrec");
  bad.real_time = true;
  EpisodeRecorder none(bad, nullptr);
  EXPECT_FALSE(RunEpisode(vo, &none).ok());
}

TEST(EpisodeRecorder, ScriptedHeadsetLooksAtTheTable) {
  const ClothSimOptions sim = DefaultClothSimOptions(Category::kTshirt);
  const HeadsetPose h = ScriptedHeadset(sim);
  const Vec3d forward = h.world_from_head.rotation.Rotate({0, 0, -1});
  const Vec3d to_table = Vec3d(0, sim.table_top_m, 0) - h.world_from_head.translation;
  EXPECT_GT(Dot(forward, to_table / Norm(to_table)), 0.999);
}

}  // namespace
}  // namespace vrg
