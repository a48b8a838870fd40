#include <gtest/gtest.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <thread>

#include "core/random.h"
#include "core/test_util.h"  // ScratchDir (header-only)
#include "core/time.h"
#include "devices/bridge/bridge_protocol.h"
#include "devices/bridge/bridge_receiver.h"
#include "devices/bridge/glove.h"
#include "devices/pose_history.h"
#include "devices/replay/raw_log.h"
#include "devices/spsc_ring.h"

namespace vrg {
namespace {

BridgePacket PosePacket(uint16_t stream, double x) {
  BridgePacket p;
  p.type = BridgeMessage::kPose;
  p.stream = stream;
  p.sender_time_ns = 123456789;
  p.source_time = 42;
  p.pose.world_from_device.translation = {x, 1.5, -0.25};
  p.pose.world_from_device.rotation = Quatd::FromAxisAngle({0, 1, 0}, 0.5);
  p.pose.linear_velocity_mps = {0.1, 0, 0};
  p.pose.flags = kBridgePositionValid | kBridgeOrientationValid | kBridgePositionTracked;
  return p;
}

BridgePacket HandPacket() {
  BridgePacket p;
  p.type = BridgeMessage::kHand;
  p.stream = 7;
  p.hand_side = HandSide::kRight;
  p.hand.active = true;
  for (int k = 0; k < kNumHandJoints; ++k) {
    HandJointPose& j = p.hand.joints[k];
    j.world_from_joint.translation = {0.01 * k, 0.8, 0.1};
    j.world_from_joint.rotation = Quatd::FromAxisAngle({1, 0, 0}, 0.05 * k);
    j.radius_m = 0.008;
    j.position_valid = true;
    j.orientation_valid = k % 2 == 0;
    j.tracked = k != 5;
  }
  return p;
}

std::vector<uint8_t> Encode(const BridgePacket& p) {
  std::vector<uint8_t> b;
  EncodeBridgePacket(p, &b);
  return b;
}

TEST(BridgeProtocol, PoseHandAndStreamInfoRoundTrip) {
  const BridgePacket pose = PosePacket(3, 0.25);
  std::vector<uint8_t> bytes = Encode(pose);
  EXPECT_EQ(bytes.size(), kBridgeHeaderBytes + 56 + 4);
  StatusOr<BridgePacket> back = ParseBridgePacket(bytes.data(), bytes.size());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->type, BridgeMessage::kPose);
  EXPECT_EQ(back->stream, 3);
  EXPECT_EQ(back->sender_time_ns, 123456789);
  EXPECT_EQ(back->source_time, 42u);
  EXPECT_EQ(back->pose.flags, pose.pose.flags);
  EXPECT_NEAR(back->pose.world_from_device.translation.x, 0.25, 1e-7);
  EXPECT_NEAR(back->pose.world_from_device.rotation.y, pose.pose.world_from_device.rotation.y,
              1e-7);

  const BridgePacket hand = HandPacket();
  bytes = Encode(hand);
  EXPECT_LE(bytes.size(), kBridgeMaxPacketBytes);
  back = ParseBridgePacket(bytes.data(), bytes.size());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->hand_side, HandSide::kRight);
  EXPECT_TRUE(back->hand.active);
  for (int k = 0; k < kNumHandJoints; ++k) {
    const HandJointPose& a = hand.hand.joints[k];
    const HandJointPose& b = back->hand.joints[k];
    EXPECT_NEAR(Norm(a.world_from_joint.translation - b.world_from_joint.translation), 0, 1e-7);
    EXPECT_EQ(a.orientation_valid, b.orientation_valid);
    EXPECT_EQ(a.tracked, b.tracked);
    EXPECT_FLOAT_EQ(b.radius_m, 0.008f);
  }
  EXPECT_NEAR(back->hand.world_from_wrist.translation.x, 0.01 * kWrist, 1e-7);

  BridgePacket info;
  info.type = BridgeMessage::kStreamInfo;
  info.stream = 9;
  info.info = {BridgeRole::kTracker, "LHR-1A2B3C4D"};
  bytes = Encode(info);
  back = ParseBridgePacket(bytes.data(), bytes.size());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->info.role, BridgeRole::kTracker);
  EXPECT_EQ(back->info.name, "LHR-1A2B3C4D");
}

TEST(BridgeProtocol, BadPacketsNameTheByteAndField) {
  const std::vector<uint8_t> good = Encode(PosePacket(1, 0));
  struct Case {
    std::function<void(std::vector<uint8_t>*)> edit;
    std::string message;
  };
  auto fix_crc = [](std::vector<uint8_t>* b) {
    const uint32_t crc = static_cast<uint32_t>(crc32(0L, b->data(), b->size() - 4));
    std::memcpy(b->data() + b->size() - 4, &crc, 4);
  };
  const std::vector<Case> cases = {
      {[](std::vector<uint8_t>* b) { b->resize(20); }, "shorter than a header"},
      {[](std::vector<uint8_t>* b) { (*b)[0] = 'X'; }, "byte 0 (magic)"},
      {[&](std::vector<uint8_t>* b) {
         (*b)[4] = 2;
         fix_crc(b);
       },
       "byte 4 (version): 2"},
      {[](std::vector<uint8_t>* b) { (*b)[40] ^= 1; }, "(crc32): mismatch"},
      {[](std::vector<uint8_t>* b) { b->push_back(0); }, "byte 14 (payload_length)"},
      {[&](std::vector<uint8_t>* b) {
         (*b)[6] = 77;
         fix_crc(b);
       },
       "byte 6 (type): unknown message type 77"},
      {[&](std::vector<uint8_t>* b) {
         const int64_t t = -5;  // not a monotonic time (differences would overflow)
         std::memcpy(b->data() + 16, &t, 8);
         fix_crc(b);
       },
       "byte 16 (sender_time_ns): -5 is not a monotonic time"},
      {[&](std::vector<uint8_t>* b) {
         const float nan = NAN;
         std::memcpy(b->data() + 36, &nan, 4);  // position.y
         fix_crc(b);
       },
       "byte 36 (position): not a finite number"},
      {[&](std::vector<uint8_t>* b) {
         const float two = 2;
         std::memcpy(b->data() + 56, &two, 4);  // orientation.w
         fix_crc(b);
       },
       "byte 44 (orientation): not a unit quaternion"},
  };
  for (const Case& c : cases) {
    std::vector<uint8_t> b = good;
    c.edit(&b);
    const StatusOr<BridgePacket> p = ParseBridgePacket(b.data(), b.size());
    ASSERT_FALSE(p.ok()) << c.message;
    EXPECT_NE(p.status().message().find(c.message), std::string::npos) << p.status().message();
  }
}

BridgePacket GlovePacket() {
  BridgePacket p;
  p.type = BridgeMessage::kGlove;
  p.stream = 5;
  p.glove.side = HandSide::kLeft;
  p.glove.active = true;
  for (int b = 0; b < kGloveBones; ++b)
    p.glove.wrist_from_bone[b] = Quatd::FromAxisAngle({1, 0, 0}, 0.1 * b);
  p.glove.battery = 0.75f;
  p.glove.signal = -61;
  return p;
}

TEST(BridgeProtocol, GloveRoundTripAndBadGlovesNameTheField) {
  const std::vector<uint8_t> bytes = Encode(GlovePacket());
  EXPECT_EQ(bytes.size(), kBridgeHeaderBytes + 252 + 4);
  StatusOr<BridgePacket> p = ParseBridgePacket(bytes.data(), bytes.size());
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->type, BridgeMessage::kGlove);
  EXPECT_EQ(p->glove.side, HandSide::kLeft);
  EXPECT_TRUE(p->glove.active);
  EXPECT_FLOAT_EQ(p->glove.battery, 0.75f);
  EXPECT_EQ(p->glove.signal, -61);
  for (int b = 0; b < kGloveBones; ++b) {
    const Quatd want = Quatd::FromAxisAngle({1, 0, 0}, 0.1 * b), got = p->glove.wrist_from_bone[b];
    EXPECT_NEAR(std::abs(got.w * want.w + got.x * want.x + got.y * want.y + got.z * want.z), 1,
                1e-6);
  }
  auto fix_crc = [](std::vector<uint8_t>* b) {
    const uint32_t crc = static_cast<uint32_t>(crc32(0L, b->data(), b->size() - 4));
    std::memcpy(b->data() + b->size() - 4, &crc, 4);
  };
  std::vector<uint8_t> bad = bytes;
  bad[32] = 2;  // side
  fix_crc(&bad);
  p = ParseBridgePacket(bad.data(), bad.size());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("byte 32 (glove.side)"), std::string::npos);
  bad = bytes;
  bad[33] = 1;  // bone set
  fix_crc(&bad);
  p = ParseBridgePacket(bad.data(), bad.size());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("byte 33 (glove.bone_set)"), std::string::npos);
  bad = bytes;
  const float two = 2;
  std::memcpy(bad.data() + 32 + 4 + 3 * 16 + 12, &two, 4);  // bone 3's w
  fix_crc(&bad);
  p = ParseBridgePacket(bad.data(), bad.size());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("byte 84 (glove.bone.orientation): not a unit"),
            std::string::npos)
      << p.status().message();
  // The wrist-tracker roles are known; the next one is not.
  BridgePacket info;
  info.type = BridgeMessage::kStreamInfo;
  info.info = {BridgeRole::kRightWrist, "LHR-00000001"};
  std::vector<uint8_t> ib = Encode(info);
  p = ParseBridgePacket(ib.data(), ib.size());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->info.role, BridgeRole::kRightWrist);
  ib[32] = 6;
  fix_crc(&ib);
  EXPECT_FALSE(ParseBridgePacket(ib.data(), ib.size()).ok());
}

// Forward kinematics: a straight glove lays every finger along -z from its knuckle with the
// skeleton's bone lengths; a left hand mirrors a right one; bone lengths hold for any pose.
TEST(Glove, ForwardKinematicsKeepsTheSkeleton) {
  const GloveSkeleton s;
  GloveState g;
  g.side = HandSide::kRight;
  g.active = true;
  Rigid3d world_from_wrist;
  world_from_wrist.translation = {0.1, 0.8, -0.2};
  world_from_wrist.rotation = Quatd::FromAxisAngle({0, 1, 0}, 0.7);
  HandInput h = HandFromGlove(g, world_from_wrist, 5, s);
  EXPECT_TRUE(h.active);
  EXPECT_EQ(h.time_ns, 5);
  const Rigid3d wrist_from_world = Inverse(world_from_wrist);
  auto local = [&](const HandInput& hand, int j) {
    return wrist_from_world * hand.joints[j].world_from_joint.translation;
  };
  const double index_length = s.finger_bones[0][0] + s.finger_bones[0][1] + s.finger_bones[0][2];
  const Vec3d tip = local(h, kIndexTip), want = s.knuckle[0] + Vec3d(0, 0, -index_length);
  EXPECT_LT(Norm(tip - want), 1e-9);
  EXPECT_TRUE(h.joints[kIndexTip].tracked);

  Rng rng(3);
  for (int b = 0; b < kGloveBones; ++b) {
    const Vec3d axis = Vec3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    g.wrist_from_bone[b] = Quatd::FromAxisAngle(axis / Norm(axis), rng.Uniform(0, 2));
  }
  h = HandFromGlove(g, world_from_wrist, 5, s);
  for (int f = 0; f < 4; ++f) {
    const int first = kIndexMetacarpal + 5 * f;
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(Norm(local(h, first + 2 + b) - local(h, first + 1 + b)), s.finger_bones[f][b],
                  1e-9);
    }
  }
  for (int b = 0; b < 3; ++b) {
    EXPECT_NEAR(Norm(local(h, kThumbMetacarpal + 1 + b) - local(h, kThumbMetacarpal + b)),
                s.thumb_bones[b], 1e-9);
  }
  GloveState left = g;
  left.side = HandSide::kLeft;
  for (Quatd& q : left.wrist_from_bone) q = {q.w, q.x, -q.y, -q.z};  // mirrored about x = 0
  const HandInput hl = HandFromGlove(left, world_from_wrist, 5, s);
  for (int j = 0; j < kNumHandJoints; ++j) {
    const Vec3d r = local(h, j), l = local(hl, j);
    EXPECT_LT(Norm(Vec3d(-r.x, r.y, r.z) - l), 1e-9) << "joint " << j;
  }
  g.active = false;
  EXPECT_FALSE(HandFromGlove(g, world_from_wrist, 5, s).joints[kIndexTip].tracked);
}

TEST(BridgeProtocol, RandomGarbageNeverParsesOrCrashes) {
  Rng rng(5);
  const std::vector<uint8_t> good = Encode(HandPacket());
  int parsed = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> b;
    if (i % 2 == 0) {
      b.resize(rng.UniformInt(1500));
      for (uint8_t& x : b) x = static_cast<uint8_t>(rng.UniformInt(256));
    } else {
      b = good;  // one to three flipped bytes: the CRC catches them
      for (uint64_t k = 0, n = 1 + rng.UniformInt(3); k < n; ++k) {
        b[rng.UniformInt(b.size())] ^= static_cast<uint8_t>(1 + rng.UniformInt(255));
      }
      if (b == good) continue;  // two flips of one byte cancelled out
    }
    parsed += ParseBridgePacket(b.data(), b.size()).ok();
  }
  EXPECT_EQ(parsed, 0);
}

TEST(BridgeClockMap, FindsTheOffsetThroughJitterFollowsDriftAndRestartsOnAJump) {
  // The sender's clock is 5 s behind the host's and runs 100 ppm slow; datagrams take 0.1 ms plus
  // up to 3 ms of queueing; one every millisecond for 20 s.
  BridgeClockMap map;
  Rng rng(3);
  const int64_t offset = 5'000'000'000;
  int64_t worst_ns = 0;
  for (int64_t k = 0; k < 20000; ++k) {
    const int64_t host_sample = 1'000'000'000 + k * 1'000'000;  // when the sample was taken
    const int64_t sender = host_sample - offset - (host_sample / 10000);  // 100 ppm
    const int64_t arrival = host_sample + 100'000 + static_cast<int64_t>(rng.Uniform() * 3e6);
    map.Observe(sender, arrival);
    ASSERT_LE(map.ToHost(sender), arrival) << "never later than the arrival";
    if (k > 2000) worst_ns = std::max(worst_ns, std::abs(map.ToHost(sender) - host_sample));
  }
  // Off by the fixed delay (0.1 ms) plus drift over the 2 s window (0.2 ms) at most.
  EXPECT_LT(worst_ns, 350'000);
  EXPECT_GT(worst_ns, 50'000) << "the fixed part of the delay cannot be seen one way";
  EXPECT_EQ(map.resets(), 0);
  // The sender restarts with its clock 10 s back: the estimate starts over at once.
  const int64_t host_sample = 30'000'000'000;
  const int64_t sender = host_sample - offset - 10'000'000'000;
  map.Observe(sender, host_sample + 100'000);
  EXPECT_EQ(map.resets(), 1);
  EXPECT_EQ(map.ToHost(sender), host_sample + 100'000);
}

TEST(SequenceTracker, CountsLossReorderDuplicatesAndRestarts) {
  SequenceTracker t;
  using V = SequenceTracker::Verdict;
  EXPECT_EQ(t.Observe(10), V::kAccept);
  EXPECT_EQ(t.Observe(11), V::kAccept);
  EXPECT_EQ(t.Observe(14), V::kAccept);  // 12, 13 missing
  EXPECT_EQ(t.lost(), 2);
  EXPECT_EQ(t.Observe(12), V::kLate);  // arrives after all
  EXPECT_EQ(t.lost(), 1);
  EXPECT_EQ(t.reordered(), 1);
  EXPECT_EQ(t.Observe(12), V::kDuplicate);
  EXPECT_EQ(t.Observe(14), V::kDuplicate);
  EXPECT_EQ(t.Observe(5), V::kDuplicate) << "inside the window, before the first: treated as seen";
  EXPECT_EQ(t.Observe(3), V::kDuplicate);
  // Wrap-around of the 32-bit sequence.
  SequenceTracker w;
  EXPECT_EQ(w.Observe(0xFFFFFFFEu), V::kAccept);
  EXPECT_EQ(w.Observe(0xFFFFFFFFu), V::kAccept);
  EXPECT_EQ(w.Observe(1), V::kAccept);
  EXPECT_EQ(w.lost(), 1);
  // A sender restart: the sequence jumps far back.
  EXPECT_EQ(w.Observe(5000), V::kAccept);
  EXPECT_EQ(w.Observe(0), V::kRestart);
  EXPECT_EQ(w.Observe(1), V::kAccept);
  // Exactly half the 32-bit ring away (seq - last = 2^31, which as int32 is INT32_MIN and cannot
  // be negated; found by fuzz_bridge_receiver): far behind, a restart.
  SequenceTracker h;
  EXPECT_EQ(h.Observe(0), V::kAccept);
  EXPECT_EQ(h.Observe(0x80000000u), V::kRestart);
  EXPECT_EQ(h.Observe(0x80000001u), V::kAccept);
  EXPECT_EQ(h.lost(), 0);
}

TEST(SpscRing, FifoAcrossThreadsAndCountedOverflow) {
  SpscRing<int64_t> ring(1000);
  EXPECT_EQ(ring.capacity(), 1024u);
  constexpr int64_t kN = 200000;
  std::thread producer([&] {
    for (int64_t i = 0; i < kN; ++i) {
      while (!ring.TryPush(i)) std::this_thread::yield();
    }
  });
  int64_t expect = 0, v = 0;
  while (expect < kN) {
    if (ring.TryPop(&v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  }
  producer.join();
  EXPECT_FALSE(ring.TryPop(&v));
  SpscRing<int> small(4);
  for (int i = 0; i < 6; ++i) small.TryPush(i);
  EXPECT_EQ(small.overflow(), 2u) << "newest dropped and counted";
  int x = -1;
  ASSERT_TRUE(small.TryPop(&x));
  EXPECT_EQ(x, 0);
}

TEST(PoseHistory, ExactInterpolatedPredictedUnknown) {
  PoseHistory h(4, 50'000'000);
  Rigid3d out;
  EXPECT_EQ(h.Query(0, &out), PoseQuery::kUnknown);
  for (int k = 0; k < 6; ++k) {  // keeps the newest 4: t = 20..50 ms
    PoseSample s;
    s.time_ns = k * 10'000'000;
    s.world_from_device.translation = {0.1 * k, 1, 0};
    s.world_from_device.rotation = Quatd::FromAxisAngle({0, 0, 1}, 0.1 * k);
    ASSERT_TRUE(h.Push(s));
  }
  PoseSample late;
  late.time_ns = 40'000'000;
  EXPECT_FALSE(h.Push(late)) << "older than the newest: refused";
  EXPECT_EQ(h.size(), 4u);
  EXPECT_EQ(h.Query(10'000'000, &out), PoseQuery::kUnknown) << "dropped from the history";
  ASSERT_EQ(h.Query(30'000'000, &out), PoseQuery::kExact);
  EXPECT_NEAR(out.translation.x, 0.3, 1e-12);
  ASSERT_EQ(h.Query(35'000'000, &out), PoseQuery::kInterpolated);
  EXPECT_NEAR(out.translation.x, 0.35, 1e-12);
  const Quatd q = Quatd::FromAxisAngle({0, 0, 1}, 0.35);
  EXPECT_NEAR(std::abs(out.rotation.w * q.w + out.rotation.z * q.z), 1, 1e-12) << "slerp";
  // Past the newest: the last two samples' motion (1 cm/ms... 10 m/s, 10 rad/s) carried on.
  ASSERT_EQ(h.Query(60'000'000, &out), PoseQuery::kPredicted);
  EXPECT_NEAR(out.translation.x, 0.6, 1e-9);
  const Quatd qp = Quatd::FromAxisAngle({0, 0, 1}, 0.6);
  EXPECT_NEAR(std::abs(out.rotation.w * qp.w + out.rotation.z * qp.z), 1, 1e-9);
  EXPECT_EQ(h.Query(101'000'000, &out), PoseQuery::kUnknown) << "beyond the prediction limit";
}

// Waits (up to 2 s) until the receiver has seen `datagrams` datagrams.
void WaitFor(const BridgeReceiver& r, int64_t datagrams) {
  const int64_t until = MonotonicNowNs() + 2'000'000'000;
  while (r.stats().datagrams < datagrams && MonotonicNowNs() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TEST(BridgeReceiver, LoopbackWithLossReorderDuplicatesAndGarbage) {
  // Every datagram is also logged raw, before parsing.
  const std::string log_path = testing::ScratchDir("bridge_raw_tap") + "/tap.vrgraw";
  std::remove(log_path.c_str());
  auto writer = RawLogWriter::Create(log_path, R"({"devices": [{"stream": 3, "kind": "bridge"}]})");
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  BridgeReceiverOptions options;
  options.raw_log = writer->get();
  options.raw_stream = 3;
  auto r = BridgeReceiver::Start(options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  auto s = BridgeSender::Connect("127.0.0.1", (*r)->port());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  // Stream 1 sends sequences 0..9 in a shuffled, lossy, duplicated order; stream 2 is clean.
  const std::vector<uint32_t> order = {0, 1, 3, 2, 2, 5, 6, 6, 9, 8};  // 4 and 7 never arrive
  int64_t sent = 0;
  for (uint32_t seq : order) {
    BridgePacket p = PosePacket(1, seq);
    p.sequence = seq;
    std::vector<uint8_t> b;
    EncodeBridgePacket(p, &b);
    ASSERT_TRUE((*s)->SendBytes(b).ok());
    ++sent;
  }
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE((*s)->Send(PosePacket(2, i)).ok());
    ++sent;
  }
  ASSERT_TRUE((*s)->SendBytes({'h', 'e', 'l', 'l', 'o'}).ok());
  ++sent;
  WaitFor(**r, sent);
  const BridgeStats st = (*r)->stats();
  EXPECT_EQ(st.datagrams, sent);
  EXPECT_EQ(st.garbage, 1);
  EXPECT_NE((*r)->last_error().find("shorter than a header"), std::string::npos);
  EXPECT_EQ(st.duplicates, 2);  // the second 2 and the second 6
  EXPECT_EQ(st.reordered, 2);   // 2 after 3, 8 after 9
  EXPECT_EQ(st.lost, 2);        // 4 and 7
  EXPECT_EQ(st.accepted, 6 + 5);
  EXPECT_EQ(st.ring_overflow, 0);
  // The consumer sees accepted packets in arrival order, with host timestamps.
  BridgeSample sample;
  std::vector<uint32_t> stream1;
  int64_t last_t = 0;
  while ((*r)->Pop(&sample)) {
    EXPECT_GE(sample.host_time_ns, last_t);
    last_t = sample.host_time_ns;
    if (sample.packet.stream == 1) stream1.push_back(sample.packet.sequence);
  }
  EXPECT_EQ(stream1, (std::vector<uint32_t>{0, 1, 3, 5, 6, 9}));

  // The raw log holds every datagram (the garbage too) in arrival order, and replaying it through
  // the receiver's filter gives the receiver's counts.
  r->reset();
  ASSERT_TRUE((*writer)->Close().ok());
  StatusOr<RawLog> log = ReadRawLog(log_path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  EXPECT_EQ(log->truncated, "");
  ASSERT_EQ(static_cast<int64_t>(log->records.size()), sent);
  for (const RawRecord& rec : log->records) {
    EXPECT_EQ(rec.kind, RawKind::kBridgeDatagram);
    EXPECT_EQ(rec.stream, 3);
  }
  EXPECT_EQ(log->records.back().bytes, "hello");
  const BridgeLogSummary summary = SummarizeBridgeLog(log->records);
  EXPECT_EQ(summary.stats.datagrams, st.datagrams);
  EXPECT_EQ(summary.stats.accepted, st.accepted);
  EXPECT_EQ(summary.stats.garbage, st.garbage);
  EXPECT_EQ(summary.stats.duplicates, st.duplicates);
  EXPECT_EQ(summary.stats.reordered, st.reordered);
  EXPECT_EQ(summary.stats.lost, st.lost);
  EXPECT_EQ(summary.pose_messages, st.accepted);
}

TEST(BridgeReceiver, AConsumerThatFallsBehindLosesTheNewestAndItIsCounted) {
  BridgeReceiverOptions o;
  o.ring_slots = 8;
  auto r = BridgeReceiver::Start(o);
  ASSERT_TRUE(r.ok());
  auto s = BridgeSender::Connect("127.0.0.1", (*r)->port());
  ASSERT_TRUE(s.ok());
  for (int i = 0; i < 20; ++i) ASSERT_TRUE((*s)->Send(PosePacket(1, i)).ok());
  WaitFor(**r, 20);
  const BridgeStats st = (*r)->stats();
  EXPECT_EQ(st.accepted, 8);
  EXPECT_EQ(st.ring_overflow, 12);
  BridgeSample sample;
  ASSERT_TRUE((*r)->Pop(&sample));
  EXPECT_EQ(sample.packet.sequence, 0u) << "the oldest are kept";
}

// A flood into a tiny receive buffer: what the kernel drops is counted (SO_RXQ_OVFL), so every
// datagram sent is either received or counted as dropped.
TEST(BridgeReceiver, DatagramsTheKernelDropsAreCounted) {
  BridgeReceiverOptions o;
  o.receive_buffer_bytes = 1024;
  o.ring_slots = 1 << 16;
  auto r = BridgeReceiver::Start(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  auto s = BridgeSender::Connect("127.0.0.1", (*r)->port());
  ASSERT_TRUE(s.ok());
  constexpr int kFlood = 50000;
  for (int i = 0; i < kFlood; ++i) ASSERT_TRUE((*s)->Send(PosePacket(1, i)).ok());
  // The counter arrives with the next datagram read: one more, once the queue has drained.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE((*s)->Send(PosePacket(1, kFlood)).ok());
  BridgeStats st;
  for (int wait = 0; wait < 500; ++wait) {
    st = (*r)->stats();
    if (st.datagrams + st.kernel_dropped == kFlood + 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(st.datagrams + st.kernel_dropped, kFlood + 1)
      << st.datagrams << " received, " << st.kernel_dropped << " dropped";
  EXPECT_GT(st.kernel_dropped, 0);
  EXPECT_EQ(st.ToJson()["kernel_dropped"], st.kernel_dropped);
}

TEST(BridgeReceiver, BadAddressesAreNamed) {
  BridgeReceiverOptions o;
  o.host = "localhost:9";
  EXPECT_NE(BridgeReceiver::Start(o).status().message().find("'localhost:9'"), std::string::npos);
  std::string host;
  uint16_t port = 0;
  EXPECT_TRUE(ParseUdpAddress("udp://127.0.0.1:7788", &host, &port).ok());
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 7788);
  EXPECT_FALSE(ParseUdpAddress("udp://127.0.0.1", &host, &port).ok());
  EXPECT_FALSE(ParseUdpAddress("udp://127.0.0.1:99999", &host, &port).ok());
  EXPECT_FALSE(ParseUdpAddress("tcp://x:1", &host, &port).ok());
}

}  // namespace
}  // namespace vrg
