#include "recorder/live_episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/test_util.h"
#include "devices/bridge/bridge_source.h"
#include "devices/bridge/glove.h"
#include "devices/hid/fake_hid.h"
#include "devices/replay/raw_log.h"
#include "devices/replay/raw_log_source.h"
#include "devices/vive/imu_headset_source.h"
#include "recorder/episode_recorder.h"
#include "recording/recording_reader.h"
#include "sim/cloth/hand_model.h"

namespace vrg {
namespace {

class FakeClock final : public Clock {
 public:
  int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(int64_t deadline_ns) override { now_ns_ = std::max(now_ns_, deadline_ns); }

 private:
  int64_t now_ns_ = 0;
};

// Hands given by `fn(seconds since the source started sending)` from `start_s` (clock time) for
// `duration_s`, then silence.
class FakeHandSource : public HandSource {
 public:
  FakeHandSource(double start_s, double duration_s,
                 std::function<std::array<HandInput, 2>(double)> fn)
      : start_ns_(static_cast<int64_t>(start_s * 1e9)),
        end_ns_(start_ns_ + static_cast<int64_t>(duration_s * 1e9)),
        fn_(std::move(fn)) {}
  void Poll(int64_t now_ns) override {
    if (now_ns < start_ns_) return;
    if (now_ns <= end_ns_) {
      hands_ = fn_((now_ns - start_ns_) * 1e-9);
      last_ = now_ns;
    } else {
      hands_ = {};
    }
  }
  const std::array<HandInput, 2>& hands() const override { return hands_; }
  int64_t last_data_ns() const override { return last_; }
  std::string description() const override { return "fake"; }

 private:
  int64_t start_ns_, end_ns_, last_ = -1;
  std::function<std::array<HandInput, 2>(double)> fn_;
  std::array<HandInput, 2> hands_{};
};

VolunteerOptions SmallGarment() {
  VolunteerOptions vo;
  vo.task = Task::kFolding;
  vo.garment.category = Category::kSkirt;
  vo.garment.seed = 1;
  vo.garment.target_vertices = 300;
  vo.sim = DefaultEpisodeSimOptions(Category::kSkirt, vo.task);
  return vo;
}

std::array<HandInput, 2> Hover(HandShape shape) {
  std::array<HandInput, 2> h;
  for (int s = 0; s < 2; ++s) {
    Rigid3d wrist;
    wrist.translation = {s == 0 ? -0.2 : 0.2, 1.0, 0.1};
    h[s] = MakeGestureHand(static_cast<HandSide>(s), wrist, shape, 0);
  }
  return h;
}

// A real-time recorder writing DIR/NAME.vrgrec (episode NAME, folding, from the "fake" source).
EpisodeRecorderOptions RealTimeRecorderOptions(const std::string& dir, const std::string& name) {
  EpisodeRecorderOptions ro;
  ro.path = dir + "/" + name + ".vrgrec";
  ro.episode_id = name;
  ro.task = "folding";
  ro.input_source = "fake";
  ro.real_time = true;
  return ro;
}

TEST(LiveEpisode, EndsOnTheSaveGestureAndRecordsInRealTime) {
  const std::string dir = testing::ScratchDir("live_episode_gesture");
  FakeClock clock;
  // Data from 2 s on: open hands for 1 s, then both index fingers pointing (save and next).
  FakeHandSource source(
      2.0, 30, [](double t) { return Hover(t < 1.0 ? HandShape::kOpen : HandShape::kIndexPoint); });
  const EpisodeRecorderOptions ro = RealTimeRecorderOptions(dir, "live");
  EpisodeRecorder rec(ro, &clock);
  StatusOr<EpisodeResult> r =
      RunLiveEpisode(SmallGarment(), LiveEpisodeOptions(), &source, &clock, &rec);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->key_frame_names.back(), "end (gesture)");
  // Simulated time 0 is when the data started (the garment settles meanwhile): open hands until
  // 1 s, then the 0.4 s hold of the gesture: ended at ~1.4 s, which the recorder paced to the
  // clock.
  EXPECT_NEAR(r->sim_s, 1.4, 0.05);
  EXPECT_NEAR(clock.NowNs() * 1e-9, 2.0 + r->sim_s, 0.05);
  auto reader = RecordingReader::Open(ro.path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_TRUE((*reader)->complete());
  EXPECT_NEAR((*reader)->header().monotonic_anchor_ns * 1e-9, 2.0, 0.01);
}

// A source that loses a device while the recorder still waits for the pilot (at 1 s) and gets it
// back mid-episode (at 2.5 s).
class FlakyDeviceSource : public FakeHandSource {
 public:
  using FakeHandSource::FakeHandSource;
  void Poll(int64_t now_ns) override {
    FakeHandSource::Poll(now_ns);
    if (!lost_ && now_ns >= 1'000'000'000) {
      lost_ = true;
      notices_.push_back({true, "fake:imu", "unplugged", now_ns});
    }
    if (!back_ && now_ns >= 2'500'000'000) {
      back_ = true;
      notices_.push_back({false, "fake:imu", "", now_ns});
    }
  }
  std::vector<DeviceNotice> TakeDeviceNotices() override { return std::move(notices_); }

 private:
  bool lost_ = false, back_ = false;
  std::vector<DeviceNotice> notices_;
};

TEST(LiveEpisode, DeviceEventsCarryTheTimeTheSourceSawThem) {
  const std::string dir = testing::ScratchDir("live_episode_devices");
  FakeClock clock;
  FlakyDeviceSource source(
      2.0, 30, [](double t) { return Hover(t < 1.0 ? HandShape::kOpen : HandShape::kIndexPoint); });
  const EpisodeRecorderOptions ro = RealTimeRecorderOptions(dir, "live");
  EpisodeRecorder rec(ro, &clock);
  ASSERT_TRUE(RunLiveEpisode(SmallGarment(), LiveEpisodeOptions(), &source, &clock, &rec).ok());
  auto reader = RecordingReader::Open(ro.path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  std::map<std::string, int64_t> at;
  for (int64_t i = 0; i < (*reader)->frames(); ++i) {
    const StatusOr<FrameRecord> f = (*reader)->ReadFrame(i);
    ASSERT_TRUE(f.ok());
    for (const auto& e : nlohmann::json::parse(f->events_json)) {
      const std::string type = e["type"];
      if (type.rfind("device_", 0) == 0) at[type] = e["time_ns"].get<int64_t>();
    }
  }
  ASSERT_EQ(at.size(), 2u);
  // Lost while waiting: stamped then (within a 2 ms wait step), before the episode's start (2 s).
  EXPECT_NEAR(at["device_lost"] * 1e-9, 1.0, 0.003);
  EXPECT_LT(at["device_lost"], (*reader)->header().monotonic_anchor_ns);
  EXPECT_NEAR(at["device_reconnected"] * 1e-9, 2.5, 0.003);
}

TEST(LiveEpisode, AHeldSaveGestureFromTheLastEpisodeDelaysTheStart) {
  const std::string dir = testing::ScratchDir("live_episode_held");
  FakeClock clock;
  // The pilot still points both index fingers for 1 s, then opens the hands for 1 s.
  FakeHandSource source(0.0, 2.0, [](double t) {
    return Hover(t < 1.0 ? HandShape::kIndexPoint : HandShape::kOpen);
  });
  const EpisodeRecorderOptions ro = RealTimeRecorderOptions(dir, "held");
  EpisodeRecorder rec(ro, &clock);
  StatusOr<EpisodeResult> r =
      RunLiveEpisode(SmallGarment(), LiveEpisodeOptions(), &source, &clock, &rec);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->key_frame_names.back(), "end (source_quiet)") << "not saved by the held gesture";
  auto reader = RecordingReader::Open(ro.path);
  ASSERT_TRUE(reader.ok());
  EXPECT_NEAR((*reader)->header().monotonic_anchor_ns * 1e-9, 1.0, 0.01) << "started when lowered";
}

TEST(LiveEpisode, EndsWhenTheSourceGoesQuietAndFailsWithoutData) {
  const std::string dir = testing::ScratchDir("live_episode_quiet");
  FakeClock clock;
  FakeHandSource source(0.0, 0.5, [](double) { return Hover(HandShape::kOpen); });
  EpisodeRecorderOptions ro = RealTimeRecorderOptions(dir, "quiet");
  EpisodeRecorder rec(ro, &clock);
  LiveEpisodeOptions o;
  o.quiet_end_s = 0.5;
  StatusOr<EpisodeResult> r = RunLiveEpisode(SmallGarment(), o, &source, &clock, &rec);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->key_frame_names.back(), "end (source_quiet)");
  EXPECT_NEAR(r->sim_s, 1.0, 0.05) << "data until 0.5 s, then 0.5 s of silence";
  EXPECT_NEAR(r->coverage_final, 1.0, 0.03) << "hovering hands leave the flat garment alone";

  // The next episode of a session must not start on the previous one's stale data.
  ro.path = dir + "/next.vrgrec";
  EpisodeRecorder next(ro, &clock);
  o.wait_for_data_s = 0.5;
  r = RunLiveEpisode(SmallGarment(), o, &source, &clock, &next);
  ASSERT_FALSE(r.ok()) << "the source went quiet and stays quiet";

  FakeHandSource silent(1e9, 1, [](double) { return Hover(HandShape::kOpen); });
  ro.path = dir + "/silent.vrgrec";
  EpisodeRecorder rec2(ro, &clock);
  r = RunLiveEpisode(SmallGarment(), o, &silent, &clock, &rec2);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.status().message().find("fake: no hand data (other than the save gesture) within 0.5 s"),
      std::string::npos)
      << r.status().message();
}

// A clock on which one sleep overshoots by `hitch_s` once the time passes `at_s` (the VR loop
// descheduled).
class HitchClock final : public Clock {
 public:
  HitchClock(double at_s, double hitch_s)
      : at_ns_(static_cast<int64_t>(at_s * 1e9)), hitch_ns_(static_cast<int64_t>(hitch_s * 1e9)) {}
  int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(int64_t deadline_ns) override {
    now_ns_ = std::max(now_ns_, deadline_ns);
    if (!hitched_ && now_ns_ >= at_ns_) {
      hitched_ = true;
      now_ns_ += hitch_ns_;
    }
  }

 private:
  int64_t at_ns_, hitch_ns_, now_ns_ = 0;
  bool hitched_ = false;
};

// After a hitch the simulator, behind the clock, takes the hands as they were at its own time (and
// catches up), so they do not jump ahead of the cloth; one further behind than max_input_lag_s
// skips ahead to that lag.
TEST(LiveEpisode, AfterAHitchTheHandsFollowTheSimulatorsTime) {
  const std::string dir = testing::ScratchDir("live_episode_hitch");
  // The hands drift along +x at 0.1 m/s from data time 0 (clock 1 s): x says when they were.
  auto drifting = [](double t) {
    std::array<HandInput, 2> h = Hover(HandShape::kOpen);
    for (int s = 0; s < 2; ++s) {
      Rigid3d wrist = h[s].world_from_wrist;
      wrist.translation.x += 0.1 * t;
      h[s] = MakeGestureHand(static_cast<HandSide>(s), wrist, HandShape::kOpen, 0);
    }
    return h;
  };
  // Max offset of the logged hands from where they were at the input's own time, and how far
  // behind the clock the simulator fell.
  auto run = [&](const std::string& name, double hitch_s) {
    HitchClock clock(2.5, hitch_s);
    FakeHandSource source(1.0, 3.0, drifting);
    const EpisodeRecorderOptions ro = RealTimeRecorderOptions(dir, name);
    EpisodeRecorder rec(ro, &clock);
    LiveEpisodeOptions o;
    o.max_seconds = 2.5;
    StatusOr<EpisodeResult> r = RunLiveEpisode(SmallGarment(), o, &source, &clock, &rec);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_NEAR(clock.NowNs() * 1e-9, 1.0 + 2.5, 0.01) << "caught up with the clock";
    if (r.ok()) {
      EXPECT_NEAR(r->max_lag_s, hitch_s, 0.005) << "the episode says how far behind";
    }
    auto reader = RecordingReader::Open(ro.path);
    EXPECT_TRUE(reader.ok()) << reader.status().ToString();
    double worst = 0;
    int64_t live_inputs = 0;
    const Status st = (*reader)->ForEach([&](const InputRecord* in, const FrameRecord*) {
      if (in == nullptr || !in->hands[0].active) return Status::Ok();
      const double t = (in->time_ns - 1'000'000'000) * 1e-9;
      const double want = drifting(t)[0].world_from_wrist.translation.x;
      worst = std::max(worst, std::abs(in->hands[0].world_from_wrist.translation.x - want));
      ++live_inputs;
      return Status::Ok();
    });
    EXPECT_TRUE(st.ok()) << st.message();
    EXPECT_GT(live_inputs, 400);
    return worst;
  };
  EXPECT_LT(run("steady", 0.0), 0.0015);
  EXPECT_LT(run("hitch", 0.3), 0.0015) << "0.3 s behind: the hands as they were (0.03 m back)";
  const double skipped = run("long_hitch", 0.8);
  EXPECT_NEAR(skipped, 0.1 * (0.8 - 0.5), 0.003) << "0.8 s behind: 0.3 s skipped";
}

// An ImuHeadsetSource on the Vive HMD of the public capture (lying still), unplugged after
// `unplug_after` reports (0: never); the hands come from another source (here silent).
std::unique_ptr<ImuHeadsetSource> CaptureHeadset(int64_t unplug_after, const Vec3d& eye,
                                                 const Vec3d& forward,
                                                 std::unique_ptr<CaptureHidBackend>* backend) {
  auto b = OpenCaptureHidBackend(std::string(VRG_CAPTURES) + "/vive_cal.pcap.gz");
  EXPECT_TRUE(b.ok()) << b.status().ToString();
  *backend = std::move(*b);
  auto imus = FindViveImuInterfaces(backend->get());
  const auto hmd = std::find_if(imus->begin(), imus->end(),
                                [](const HidDeviceInfo& d) { return d.product_id == 0x2000; });
  EXPECT_NE(hmd, imus->end());
  if (unplug_after > 0) (*backend)->UnplugAfter(hmd->path, unplug_after);
  auto imu = ViveImuDevice::Open(backend->get(), *hmd);
  EXPECT_TRUE(imu.ok()) << imu.status().ToString();
  return std::make_unique<ImuHeadsetSource>(
      std::make_unique<FakeHandSource>(0, 0, [](double) { return std::array<HandInput, 2>{}; }),
      std::move(*imu), hmd->product_id, eye, forward);
}

// The reference sender's glove fit: bone orientations fitted to a scripted hand put every
// fingertip back where the scripted hand has it (within reach of the skeleton), so the pinch
// aperture — what grasping reads — survives the trip through a glove.
TEST(Glove, FittedToScriptedHandsReproducesTheFingertips) {
  Rigid3d wrist;
  wrist.translation = {0.2, 0.75, 0.1};
  wrist.rotation = Quatd::FromAxisAngle({0.6, 0, 0.8}, 1.1);
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    for (double aperture : {0.0, 0.01, 0.03, 0.06, 0.1}) {
      const HandInput scripted = MakeScriptedHand(side, wrist, aperture, 0);
      const GloveState g = GloveFromHand(side, scripted);
      const HandInput h = HandFromGlove(g, wrist, 0);
      for (HandJoint tip : {kIndexTip, kMiddleTip, kRingTip, kLittleTip}) {
        EXPECT_LT(Norm(h.JointPosition(tip) - scripted.JointPosition(tip)), 1e-6)
            << "joint " << tip << " aperture " << aperture;
      }
      EXPECT_LT(Norm(h.JointPosition(kThumbTip) - scripted.JointPosition(kThumbTip)), 0.003)
          << "aperture " << aperture;
      EXPECT_NEAR(Norm(h.JointPosition(kThumbTip) - h.JointPosition(kIndexTip)), aperture, 0.003);
    }
  }
  const GloveState fist = GloveFromHand(
      HandSide::kRight, MakeGestureHand(HandSide::kRight, wrist, HandShape::kFist, 0));
  const HandInput h = HandFromGlove(fist, wrist, 0);
  const HandInput want = MakeGestureHand(HandSide::kRight, wrist, HandShape::kFist, 0);
  EXPECT_LT(Norm(h.JointPosition(kMiddleTip) - want.JointPosition(kMiddleTip)), 1e-6);
}

// Glove + wrist-tracker streams become the hand: composed while both are fresh, with the glove
// sample's time; a silent tracker leaves the hand to go stale.
TEST(BridgePilotState, ComposesAGloveAndItsWristTracker) {
  BridgePilotState pilot(250'000'000);
  auto sample = [](int64_t host_ns, BridgePacket p) {
    BridgeSample s;
    s.host_time_ns = host_ns;
    p.sender_time_ns = host_ns;
    s.packet = p;
    return s;
  };
  BridgePacket info;
  info.type = BridgeMessage::kStreamInfo;
  info.stream = 3;
  info.info = {BridgeRole::kRightWrist, "wrist"};
  auto take = [&](int64_t host_ns, const BridgePacket& p) {
    pilot.Push(sample(host_ns, p));
    pilot.Advance(host_ns);
  };
  take(0, info);
  Rigid3d wrist;
  wrist.translation = {0, 0.9, 0};
  const HandInput scripted = MakeScriptedHand(HandSide::kRight, wrist, 0.0, 0);
  BridgePacket glove;
  glove.type = BridgeMessage::kGlove;
  glove.stream = 2;
  glove.glove = GloveFromHand(HandSide::kRight, scripted);
  take(1'000'000, glove);
  EXPECT_FALSE(pilot.hands()[1].active) << "no wrist pose yet";
  BridgePacket pose;
  pose.type = BridgeMessage::kPose;
  pose.stream = 3;
  pose.pose.world_from_device = wrist;
  pose.pose.flags = kBridgePositionValid | kBridgeOrientationValid;
  take(2'000'000, pose);
  ASSERT_TRUE(pilot.hands()[1].active);
  EXPECT_FALSE(pilot.hands()[0].active);
  EXPECT_EQ(pilot.hands()[1].time_ns, 1'000'000) << "the glove sample's time";
  EXPECT_LT(Norm(pilot.hands()[1].JointPosition(kIndexTip) - scripted.JointPosition(kIndexTip)),
            1e-6);
  take(300'000'000, glove);  // the tracker went quiet 298 ms ago
  EXPECT_FALSE(pilot.hands()[1].active);
}

// Messages are taken in by their stamp (sender time on the host clock), not their arrival: after a
// stall of the receiving side the backlog arrives at once, and the state as of a time inside the
// stall is the hand that was sent then.
TEST(BridgePilotState, TakesMessagesInByTheTimeTheyWereTaken) {
  BridgePilotState pilot(250'000'000);
  auto hand_at = [](int64_t sender_ns) {  // the hand's x says when it was sent (1 m per s)
    BridgePacket p;
    p.type = BridgeMessage::kHand;
    p.stream = 1;
    p.hand_side = HandSide::kLeft;
    Rigid3d wrist;
    wrist.translation = {sender_ns * 1e-9, 0.9, 0};
    p.hand = MakeScriptedHand(HandSide::kLeft, wrist, 0.05, 0);
    p.sender_time_ns = sender_ns;
    return p;
  };
  const int64_t ms = 1'000'000;
  for (int64_t t = 0; t <= 500 * ms; t += 4 * ms) {  // 1 ms transport delay
    pilot.Push({t + ms, hand_at(t)});
    pilot.Advance(t + ms);
    ASSERT_EQ(pilot.hands()[0].time_ns, t + ms);
  }
  for (int64_t t = 504 * ms; t <= 800 * ms; t += 4 * ms) pilot.Push({800 * ms, hand_at(t)});
  pilot.Advance(600 * ms);
  ASSERT_TRUE(pilot.hands()[0].active);
  EXPECT_EQ(pilot.hands()[0].time_ns, 597 * ms) << "sent at 596 ms, + the 1 ms delay";
  EXPECT_NEAR(pilot.hands()[0].world_from_wrist.translation.x, 0.596, 1e-9);
  EXPECT_EQ(pilot.pending(), 51u) << "600..800 ms wait";
  EXPECT_EQ(pilot.last_data_ns(), 597 * ms);
  pilot.Advance(801 * ms);
  EXPECT_EQ(pilot.pending(), 0u);
  EXPECT_NEAR(pilot.hands()[0].world_from_wrist.translation.x, 0.8, 1e-9);
  pilot.Advance(1100 * ms);
  EXPECT_FALSE(pilot.hands()[0].active) << "stale 0.25 s after its stamp";
}

// Pose streams keep their recent samples: the headset as of an Advance() time between samples is
// its motion predicted there (not the last sample), and any tracker answers "where at time t".
TEST(BridgePilotState, TrackersAnswerWhereTheyWereAtATime) {
  BridgePilotState pilot(250'000'000);
  auto info = [](uint16_t stream, BridgeRole role, const char* name) {
    BridgePacket p;
    p.type = BridgeMessage::kStreamInfo;
    p.stream = stream;
    p.info = {role, name};
    return BridgeSample{1'000'000, p};  // sent at 0, the same 1 ms transport delay
  };
  // Both move along +x at 0.5 m/s; samples every 11 ms (90 Hz), 1 ms transport delay.
  auto pose_at = [](uint16_t stream, int64_t t_ns) {
    BridgePacket p;
    p.type = BridgeMessage::kPose;
    p.stream = stream;
    p.sender_time_ns = t_ns;
    p.pose.world_from_device.translation = {0.5 * t_ns * 1e-9, 1.6, 0};
    p.pose.flags = kBridgePositionValid | kBridgeOrientationValid;
    return BridgeSample{t_ns + 1'000'000, p};
  };
  pilot.Push(info(0, BridgeRole::kHeadset, "hmd"));
  pilot.Push(info(7, BridgeRole::kTracker, "table"));
  const int64_t ms = 1'000'000;
  for (int64_t t = 0; t <= 110 * ms; t += 11 * ms) {
    pilot.Push(pose_at(0, t));
    pilot.Push(pose_at(7, t));
  }
  pilot.Advance(116 * ms);  // 5 ms after the newest sample's stamp (111 ms)
  ASSERT_TRUE(pilot.headset().valid);
  EXPECT_NEAR(pilot.headset().world_from_head.translation.x, 0.5 * 0.115, 1e-9) << "predicted";
  Rigid3d at;
  EXPECT_EQ(pilot.PoseAt(7, 50 * ms, &at), PoseQuery::kInterpolated);
  EXPECT_NEAR(at.translation.x, 0.5 * 0.049, 1e-9) << "stamp 50 ms = sent at 49 ms";
  EXPECT_EQ(pilot.PoseAt(7, 56 * ms, &at), PoseQuery::kExact);
  EXPECT_EQ(pilot.PoseAt(7, 200 * ms, &at), PoseQuery::kUnknown) << "beyond 50 ms of prediction";
  EXPECT_EQ(pilot.PoseAt(3, 50 * ms, &at), PoseQuery::kUnknown) << "no such stream";
  const std::vector<BridgePilotState::PoseStream> streams = pilot.pose_streams();
  ASSERT_EQ(streams.size(), 2u);
  EXPECT_EQ(streams[1].stream, 7);
  EXPECT_EQ(streams[1].role, BridgeRole::kTracker);
  EXPECT_EQ(streams[1].name, "table");
  EXPECT_EQ(streams[1].newest_ns, 111 * ms);
  pilot.Advance(400 * ms);
  EXPECT_FALSE(pilot.headset().valid) << "stale";
}

// A stream whose data stops for longer than kGapNs is a gap, named after the stream's announced
// name, at the stamp of the message that ended it; the stream-info beacon does not count.
TEST(BridgePilotState, AStalledStreamIsAGap) {
  BridgePilotState pilot(250'000'000);
  BridgePacket info;
  info.type = BridgeMessage::kStreamInfo;
  info.stream = 1;
  info.info = {BridgeRole::kLeftHand, "left glove"};
  pilot.Push({0, info});
  auto hand = [](int64_t t_ns) {
    BridgePacket p;
    p.type = BridgeMessage::kHand;
    p.stream = 1;
    p.hand_side = HandSide::kLeft;
    p.hand = MakeScriptedHand(HandSide::kLeft, Rigid3d(), 0.05, 0);
    p.sender_time_ns = t_ns;
    return BridgeSample{t_ns, p};
  };
  const int64_t ms = 1'000'000;
  for (int64_t t = 0; t <= 200 * ms; t += 4 * ms) pilot.Push(hand(t));
  for (int64_t t = 500 * ms; t <= 600 * ms; t += 4 * ms) pilot.Push(hand(t));
  pilot.Advance(600 * ms);
  const std::vector<DeviceNotice> gaps = pilot.TakeGaps();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_FALSE(gaps[0].lost);
  EXPECT_EQ(gaps[0].device, "bridge:left glove");
  EXPECT_EQ(gaps[0].gap_ns, 300 * ms);
  EXPECT_EQ(gaps[0].time_ns, 500 * ms);
  EXPECT_TRUE(pilot.TakeGaps().empty()) << "taken once";
}

// A session's glove scale travels in its raw log: a replay composes the gloves with the same,
// larger skeleton (every joint 1.25x as far from the wrist for the same bones); a bad value in the
// header is named.
TEST(RawLogHandSource, ComposesGlovesWithTheSkeletonScaleOfItsLog) {
  const std::string dir = testing::ScratchDir("glove_scale");
  Rigid3d wrist;
  wrist.translation = {0, 0.9, 0};
  GloveState g;
  g.side = HandSide::kLeft;
  g.active = true;  // straight fingers
  auto write_log = [&](const std::string& path, const std::string& header) {
    auto w = RawLogWriter::Create(path, header);
    ASSERT_TRUE(w.ok()) << w.status().message();
    BridgePacket info, pose, glove;
    info.type = BridgeMessage::kStreamInfo;
    info.stream = 3;
    info.info = {BridgeRole::kLeftWrist, "wrist"};
    pose.type = BridgeMessage::kPose;
    pose.stream = 3;
    pose.sequence = 1;  // after the stream's info (the filter drops duplicates)
    pose.pose.world_from_device = wrist;
    pose.pose.flags = kBridgePositionValid | kBridgeOrientationValid;
    glove.type = BridgeMessage::kGlove;
    glove.stream = 1;
    glove.glove = g;
    int64_t t = 0;
    for (const BridgePacket& p : {info, pose, glove}) {
      std::vector<uint8_t> bytes;
      EncodeBridgePacket(p, &bytes);
      ASSERT_TRUE((*w)->Append({RawKind::kBridgeDatagram, 0, t += 1000,
                                std::string(bytes.begin(), bytes.end())})
                      .ok());
    }
    ASSERT_TRUE((*w)->Close().ok());
  };
  write_log(dir + "/scaled.vrgraw", RawLogHeaderJson({}, 1, "udp://127.0.0.1:7788", 1.25));
  auto replay = RawLogHandSource::Open(dir + "/scaled.vrgraw");
  ASSERT_TRUE(replay.ok()) << replay.status().message();
  (*replay)->Poll(0);
  (*replay)->Poll(1'000'000);
  const HandInput& h = (*replay)->hands()[0];
  ASSERT_TRUE(h.active);
  const HandInput plain = HandFromGlove(g, wrist, 0);
  for (HandJoint j : {kThumbTip, kIndexTip, kLittleTip}) {
    EXPECT_NEAR(Norm(h.JointPosition(j) - wrist.translation),
                1.25 * Norm(plain.JointPosition(j) - wrist.translation), 1e-6);  // f32 wire
  }
  write_log(dir + "/bad.vrgraw",
            R"({"devices": [{"stream": 0, "kind": "bridge", "glove_scale": -1}]})");
  replay = RawLogHandSource::Open(dir + "/bad.vrgraw");
  ASSERT_FALSE(replay.ok());
  EXPECT_NE(replay.status().message().find("glove_scale"), std::string::npos);
  EXPECT_NE(replay.status().message().find("bad.vrgraw"), std::string::npos);
}

TEST(ImuHeadsetSource, HeadsetOrientationFromTheImuAtAFixedEye) {
  const Vec3d eye(0, 1.6, -0.9), forward(0, -0.5, 0.87);
  std::unique_ptr<CaptureHidBackend> backend;
  std::unique_ptr<ImuHeadsetSource> source = CaptureHeadset(0, eye, forward, &backend);
  EXPECT_TRUE(source->axes().known);
  EXPECT_EQ(source->axes().model, "Vive");
  EXPECT_FALSE(source->headset().valid) << "no IMU data yet";
  // The reader may fill the 4,096-report ring before the first Poll: ~4,400 samples at least.
  for (int64_t k = 0; k < 2000 && source->imu_samples() < 3000; ++k) {
    source->Poll(k * 5'000'000);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_GE(source->imu_samples(), 3000);
  const HeadsetPose h = source->headset();
  ASSERT_TRUE(h.valid);
  EXPECT_EQ(h.world_from_head.translation, eye);
  const Quatd& q = h.world_from_head.rotation;
  EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-9);
  // Yaw was turned so that the view, projected on the floor, points along `forward`.
  const Vec3d look = q.Rotate({0, 0, -1});
  ASSERT_GT(std::hypot(look.x, look.z), 0.1);
  EXPECT_NEAR(std::atan2(look.x, look.z), std::atan2(forward.x, forward.z), 0.05);
  EXPECT_NE(source->description().find("vive:LHR-D8EC5307+fake"), std::string::npos)
      << source->description();
  // No loss; gaps, if any (the capture's own, or reports a full ring dropped while the reader
  // outran the first polls), are notices with their length, and counted.
  const std::vector<DeviceNotice> notices = source->TakeDeviceNotices();
  for (const DeviceNotice& n : notices) {
    EXPECT_FALSE(n.lost);
    EXPECT_GT(n.gap_ns, ImuHeadsetSource::kImuGapNs);
    EXPECT_EQ(n.device, "vive:LHR-D8EC5307");
  }
  const nlohmann::json stats = source->StatsJson()["imu"];
  EXPECT_EQ(stats["gaps"].get<size_t>(), notices.size());
  EXPECT_EQ(stats["samples"].get<int64_t>(), source->imu_samples());
}

// Reports a full ring dropped are a gap on the device's clock: noticed (a device_gap in a
// recording) with its cause, and counted. Deterministic: the capture's HMD is first logged raw,
// then served from the log gated report by report, so the reader (with a 64-report ring) drops
// exactly the reports the gate lets through beyond what the ring holds.
TEST(ImuHeadsetSource, ReportsDroppedByAFullRingAreAGap) {
  const std::string dir = testing::ScratchDir("imu_ring_gap");
  const std::string path = dir + "/hmd.vrgraw";
  auto b = OpenCaptureHidBackend(std::string(VRG_CAPTURES) + "/vive_cal.pcap.gz");
  ASSERT_TRUE(b.ok());
  const auto imus = FindViveImuInterfaces(b->get());
  const HidDeviceInfo hmd = *std::find_if(
      imus->begin(), imus->end(), [](const HidDeviceInfo& d) { return d.product_id == 0x2000; });
  (*b)->UnplugAfter(hmd.path, 1000);
  {
    auto log = RawLogWriter::Create(path, RawLogHeaderJson({hmd}));
    ASSERT_TRUE(log.ok());
    ViveImuDeviceOptions io;
    io.ring_slots = 2048;
    io.raw_log = log->get();
    auto imu = ViveImuDevice::Open(b->get(), hmd, io);
    ASSERT_TRUE(imu.ok());
    for (int k = 0; k < 5000 && !(*imu)->lost(); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE((*imu)->lost());
    imu->reset();
    ASSERT_TRUE((*log)->Close().ok());
  }
  StatusOr<RawLog> raw = ReadRawLog(path);
  ASSERT_TRUE(raw.ok());
  std::vector<int64_t> report_ns;
  for (const RawRecord& r : raw->records) {
    if (r.kind == RawKind::kInputReport) report_ns.push_back(r.host_ns);
  }
  ASSERT_EQ(report_ns.size(), 1000u);
  auto replay = RawLogHidBackend::Load(path);
  ASSERT_TRUE(replay.ok());
  std::atomic<int64_t> gate{std::numeric_limits<int64_t>::min()};
  (*replay)->SetGate([&gate] { return gate.load(); });
  ViveImuDeviceOptions io;
  io.ring_slots = 64;
  auto imu = ViveImuDevice::Open(replay->get(), (*(*replay)->Enumerate(0x28de, 0x2000))[0], io);
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  ViveImuDevice* device = imu->get();
  // Lets the reader read every report logged up to report `k` and waits until it has, as the
  // ring's drops say: the reports beyond its free slots are dropped.
  auto let_through = [&](size_t k, int64_t drops) {
    gate.store(report_ns[k]);
    for (int i = 0; i < 5000 && device->ring_overflow() < drops; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_EQ(device->ring_overflow(), drops);
  };
  // Reports logged at or before report k's time (the capture served some in the same tick).
  auto admitted = [&](size_t k) {
    return static_cast<int64_t>(std::upper_bound(report_ns.begin(), report_ns.end(), report_ns[k]) -
                                report_ns.begin());
  };
  const int64_t first = admitted(99), second = admitted(199);
  ASSERT_GT(first, 64);
  ASSERT_GT(second - first, 64);
  let_through(99, first - 64);
  ImuHeadsetSource source(
      std::make_unique<FakeHandSource>(0, 0, [](double) { return std::array<HandInput, 2>{}; }),
      std::move(*imu), hmd.product_id, Vec3d(0, 1.6, -0.9), Vec3d(0, 0, 1));
  source.Poll(5'000'000);      // the 64 oldest (the ring's capacity); the rest were dropped
  source.TakeDeviceNotices();  // the capture's own gaps among them (put down to the ring too)
  let_through(199, (first - 64) + (second - first - 64));
  source.Poll(10'000'000);  // 64 more, from the first report after the gate moved
  const std::vector<DeviceNotice> notices = source.TakeDeviceNotices();
  ASSERT_FALSE(notices.empty());
  const DeviceNotice& n = notices.front();  // then, maybe, one of the capture's own gaps
  EXPECT_FALSE(n.lost);
  EXPECT_EQ(n.detail, "reports dropped (ring overflow)");
  // The first - 64 dropped reports, ~1 ms of samples each (the device clock's own spacing).
  EXPECT_GT(n.gap_ns, (first - 64) * 900'000) << n.gap_ns;
  EXPECT_EQ(source.StatsJson()["imu"]["ring_overflow"].get<int64_t>(), second - 128);
}

TEST(ImuHeadsetSource, AnUnpluggedImuIsReportedOnceAndGivesNoHeadset) {
  std::unique_ptr<CaptureHidBackend> backend;
  std::unique_ptr<ImuHeadsetSource> source =
      CaptureHeadset(1000, Vec3d(0, 1.6, -0.9), Vec3d(0, 0, 1), &backend);
  std::vector<DeviceNotice> notices;
  int64_t polled_ns = 0;
  for (int64_t k = 0; k < 2000 && notices.empty(); ++k) {
    polled_ns = k * 5'000'000;
    source->Poll(polled_ns);
    for (const DeviceNotice& n : source->TakeDeviceNotices()) {
      if (n.gap_ns == 0) notices.push_back(n);  // gaps: the capture's own and the ring's
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_TRUE(notices[0].lost);
  EXPECT_EQ(notices[0].time_ns, polled_ns) << "stamped by the poll that saw it";
  EXPECT_EQ(notices[0].device, "vive:LHR-D8EC5307");
  EXPECT_NE(notices[0].detail.find("unplugged"), std::string::npos) << notices[0].detail;
  EXPECT_FALSE(source->headset().valid);
  source->Poll(20'000'000'000);
  for (const DeviceNotice& n : source->TakeDeviceNotices()) {
    EXPECT_GT(n.gap_ns, 0) << "reported once; no reopen without one";
  }
}

TEST(ImuHeadsetSource, ARepluggedImuIsReopenedOnArrivalOffTheVrLoop) {
  // Unplugged after 1,000 reports; the hotplug monitor then reports it back (the device serves its
  // reports again) and the source reopens it on its own thread.
  auto b = OpenCaptureHidBackend(std::string(VRG_CAPTURES) + "/vive_cal.pcap.gz");
  ASSERT_TRUE(b.ok());
  CaptureHidBackend* backend = b->get();
  const auto imus = FindViveImuInterfaces(backend);
  const HidDeviceInfo hmd = *std::find_if(
      imus->begin(), imus->end(), [](const HidDeviceInfo& d) { return d.product_id == 0x2000; });
  backend->UnplugAfter(hmd.path, 1000);
  auto imu = ViveImuDevice::Open(backend, hmd);
  ASSERT_TRUE(imu.ok());
  FakeHotplugMonitor hotplug;
  std::atomic<int> reopens{0};
  ImuHeadsetSource source(
      std::make_unique<FakeHandSource>(0, 0, [](double) { return std::array<HandInput, 2>{}; }),
      std::move(*imu), hmd.product_id, Vec3d(0, 1.6, -0.9), Vec3d(0, 0, 1),
      [&]() -> StatusOr<std::unique_ptr<ViveImuDevice>> {
        ++reopens;
        return ViveImuDevice::Open(backend, hmd);
      },
      &hotplug, /*retry_s=*/1000);
  std::vector<DeviceNotice> notices;
  int64_t now = 0;
  auto poll_until = [&](const std::function<bool()>& done) {
    for (int k = 0; k < 3000 && !done(); ++k) {
      source.Poll(now += 5'000'000);
      for (const DeviceNotice& n : source.TakeDeviceNotices()) {
        if (n.gap_ns == 0) notices.push_back(n);  // losses and returns only
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  poll_until([&] { return !notices.empty(); });
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_TRUE(notices[0].lost);
  source.Poll(now += 5'000'000);
  EXPECT_EQ(reopens.load(), 0) << "no arrival yet and the retry timer is far away";
  backend->Replug(hmd.path);
  hotplug.Inject({true, 0x28de, 0x2000, 1, 62, 0});
  poll_until([&] { return notices.size() >= 2 && source.headset().valid; });
  ASSERT_EQ(notices.size(), 2u);
  EXPECT_FALSE(notices[1].lost) << "reconnected";
  EXPECT_EQ(notices[1].device, "vive:LHR-D8EC5307");
  EXPECT_EQ(reopens.load(), 1);
  EXPECT_EQ(source.reconnects(), 1);
  EXPECT_TRUE(source.headset().valid) << "the reopened IMU drives the headset again";
}

// A replugged headset comes back whole: ReopenViveHeadset reopens the IMU and the lightcap
// logger that was lost with it (same raw log, same stream), and leaves a healthy logger alone.
TEST(ReopenViveHeadset, BringsBackTheImuAndItsLightcapLogger) {
  const std::string dir = testing::ScratchDir("reopen_vive");
  auto b = OpenCaptureHidBackend(std::string(VRG_CAPTURES) + "/vive_cal.pcap.gz");
  ASSERT_TRUE(b.ok());
  CaptureHidBackend* backend = b->get();
  const auto imus = FindViveImuInterfaces(backend);
  ASSERT_TRUE(imus.ok());
  const HidDeviceInfo hmd = *std::find_if(
      imus->begin(), imus->end(), [](const HidDeviceInfo& d) { return d.product_id == 0x2000; });
  const auto same = backend->Enumerate(hmd.vendor_id, hmd.product_id);
  ASSERT_TRUE(same.ok());
  const auto lc = std::find_if(same->begin(), same->end(), [&](const HidDeviceInfo& d) {
    return d.interface_number == 1 && d.serial == hmd.serial;
  });
  ASSERT_NE(lc, same->end());
  auto log = RawLogWriter::Create(dir + "/session.vrgraw", RawLogHeaderJson({hmd, *lc}, 1));
  ASSERT_TRUE(log.ok());
  ViveImuDeviceOptions io;
  io.raw_log = log->get();
  io.raw_stream = 1;
  backend->UnplugAfter(hmd.path, 500);
  backend->UnplugAfter(lc->path, 200);
  auto imu = ViveImuDevice::Open(backend, hmd, io);
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  auto opened = RawHidLogger::Open(backend, *lc, log->get(), 2);
  ASSERT_TRUE(opened.ok());
  std::unique_ptr<RawHidLogger> lightcap = std::move(*opened);
  for (int k = 0; k < 5000 && !((*imu)->lost() && lightcap->lost()); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(lightcap->lost());
  EXPECT_EQ(lightcap->reports(), 200);
  backend->Replug(hmd.path);
  backend->Replug(lc->path);
  auto again = ReopenViveHeadset(backend, hmd, io, &lightcap, 2);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ASSERT_NE(lightcap, nullptr);
  for (int k = 0; k < 5000 && lightcap->reports() < 100; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_GE(lightcap->reports(), 100) << "the new logger logs the lightcap reports again";
  EXPECT_FALSE(lightcap->lost());
  const RawHidLogger* healthy = lightcap.get();
  again = ReopenViveHeadset(backend, hmd, io, &lightcap, 2);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(lightcap.get(), healthy) << "a logger that still reads is left alone";
}

}  // namespace
}  // namespace vrg
