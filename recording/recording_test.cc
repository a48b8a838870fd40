#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "core/file_util.h"
#include "recording/recording_check.h"
#include "recording/recording_json.h"
#include "recording/recording_reader.h"
#include "recording/recording_test_util.h"
#include "recording/recording_writer.h"
#include "sim/garment/garment_gltf.h"

namespace vrg {
namespace {

using testing::ScratchDir;
using testing::TestFrame;
using testing::TestHeader;
using testing::TestInput;

void ExpectHandEq(const HandInput& a, const HandInput& b) {
  EXPECT_EQ(a.active, b.active);
  EXPECT_EQ(a.time_ns, b.time_ns);
  for (int j = 0; j < kNumHandJoints; ++j) {
    EXPECT_EQ(a.joints[j].world_from_joint.translation.x,
              b.joints[j].world_from_joint.translation.x);
    EXPECT_EQ(a.joints[j].world_from_joint.rotation.z, b.joints[j].world_from_joint.rotation.z);
    EXPECT_EQ(a.joints[j].tracked, b.joints[j].tracked);
    EXPECT_EQ(a.joints[j].orientation_valid, b.joints[j].orientation_valid);
  }
}

// Writes `frames` frames (with an input before each) and closes unless `close` is false.
std::string WriteTestRecording(const std::string& dir, int frames, bool close = true) {
  const std::string path = dir + "/test.vrgrec";
  const RecordingHeader h = TestHeader();
  auto w = RecordingWriter::Create(path, h, {});
  EXPECT_TRUE(w.ok()) << w.status().ToString();
  for (int i = 0; i < frames; ++i) {
    EXPECT_TRUE((*w)->AppendInput(TestInput(i)).ok());
    EXPECT_TRUE((*w)->AppendFrame(TestFrame(h, i)).ok());
  }
  if (close) {
    EXPECT_TRUE((*w)->Close({{"coverage_final", 0.5}}).ok());
  }
  return path;
}

std::string Slurp(const std::string& path) { return *ReadFileToString(path); }
void Spit(const std::string& path, const std::string& data) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
}

TEST(RecordFormat, HandRoundTripIsExactAfterQuantization) {
  Rng rng(3);
  const HandInput h = testing::TestHand(HandSide::kLeft, &rng, true);
  const HandInput q = QuantizeHand(h);
  ExpectHandEq(QuantizeHand(q), q);  // idempotent: the simulator sees what the file holds
  EXPECT_NEAR(q.joints[4].world_from_joint.translation.y,
              h.joints[4].world_from_joint.translation.y, 1e-6);
  std::string s;
  ByteWriter w(&s);
  PackHand(h, &w);
  EXPECT_EQ(s.size(), kPackedHandSize);
}

TEST(RecordFormat, FrameDecodeRejectsBadFields) {
  const RecordingHeader h = TestHeader();
  const FrameRecord f = TestFrame(h, 2);
  const std::string payload = EncodeFrame(f);
  ASSERT_TRUE(DecodeFrame(payload, 100, h.garment.vertex_count()).ok());
  // Vertex count that disagrees with the header.
  StatusOr<FrameRecord> bad = DecodeFrame(payload, 100, h.garment.vertex_count() + 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("byte 120: vertex_count"), std::string::npos)
      << bad.status().message();
  // Truncated payload names the field it ends in.
  bad = DecodeFrame(payload.substr(0, 30), 100, -1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("byte 120: vertex_count 36 does not fit the record"),
            std::string::npos)
      << bad.status().message();
}

TEST(RecordingHeader, JsonRoundTripIsExact) {
  RecordingHeader h = TestHeader();
  h.sim.position_iterations = 7;
  h.garment.params["half_width"] = 0.3123456789;
  const nlohmann::json j = RecordingHeaderToJson(h);
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(nlohmann::json::parse(j.dump()), "x");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->garment.rest_positions, h.garment.rest_positions);
  EXPECT_EQ(back->garment.nocs, h.garment.nocs);
  EXPECT_EQ(back->garment.faces, h.garment.faces);
  EXPECT_EQ(back->garment.params, h.garment.params);
  EXPECT_EQ(back->sim.position_iterations, 7);
  EXPECT_EQ(back->sim.total_mass_kg, h.sim.total_mass_kg);
  EXPECT_EQ(back->world_from_canonical.translation.y, 0.6);
  EXPECT_EQ(RecordingHeaderToJson(*back), j);
}

// A real format-1 file, written by the generator before worn shapes existed (seed 0's Top), reads
// as flat NOCS, and its content hash is the one the recordings made from it carry.
TEST(RecordingHeader, AGarmentFileFromBeforeWornShapesHashesAsItsRecordingsSay) {
  auto g = ReadGarmentGlb(std::string(VRG_GOLDEN) + "/garment_format1_Top_seed0.glb");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->nocs_shape(), NocsShape::kFlat);
  EXPECT_EQ(g->canonical_box.max.y, 0.01);
  EXPECT_EQ(g->nocs, ComputeNocs(g->rest_positions, g->canonical_box));
  EXPECT_EQ(GarmentContentHash(*g), "fnv1a64:1e74ce83ccc1fb06");
}

// A worn-NOCS garment carries its worn shape; headers written before worn shapes existed have no
// nocs_shape and read as flat NOCS, with the same content hash as before.
TEST(RecordingHeader, WornShapesRoundTripAndOldHeadersReadAsFlatNocs) {
  RecordingHeader h = TestHeader();
  const std::string flat_hash = GarmentContentHash(h.garment);
  nlohmann::json j = RecordingHeaderToJson(h);
  EXPECT_EQ(j["garment"]["nocs_shape"], "flat");
  EXPECT_FALSE(j["garment"].contains("worn_positions"));
  j["garment"].erase("nocs_shape");
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->garment.nocs_shape(), NocsShape::kFlat);
  EXPECT_EQ(GarmentContentHash(back->garment), flat_hash);

  for (Vec3f p : h.garment.rest_positions) h.garment.worn_positions.push_back({p.x, 0.1f, p.z});
  h.garment.nocs = ComputeNocs(h.garment.worn_positions, h.garment.canonical_box);
  h.garment_hash = GarmentContentHash(h.garment);
  EXPECT_NE(h.garment_hash, flat_hash);
  j = RecordingHeaderToJson(h);
  EXPECT_EQ(j["garment"]["nocs_shape"], "worn");
  back = RecordingHeaderFromJson(nlohmann::json::parse(j.dump()), "new.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->garment.worn_positions, h.garment.worn_positions);
  EXPECT_EQ(back->garment.nocs_shape(), NocsShape::kWorn);
  nlohmann::json flat_with_worn = j;
  flat_with_worn["garment"]["nocs_shape"] = "flat";
  back = RecordingHeaderFromJson(flat_with_worn, "odd.vrgrec");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("odd.vrgrec: field 'garment.worn_positions': present"),
            std::string::npos)
      << back.status().message();
  j["garment"].erase("worn_positions");
  back = RecordingHeaderFromJson(j, "cut.vrgrec");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("cut.vrgrec: field 'garment.worn_positions'"),
            std::string::npos)
      << back.status().message();
}

TEST(RecordingHeader, HeadersFromBeforeTheStrainLimitReadAsRunWithoutIt) {
  nlohmann::json j = RecordingHeaderToJson(TestHeader());
  EXPECT_EQ(j["sim"]["strain_limit"], ClothSimOptions().strain_limit);
  j["sim"].erase("strain_limit");
  j["sim"].erase("strain_limit_sweeps");
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sim.strain_limit, 0) << "off, as the simulator that wrote it ran";
  j["sim"]["strain_limit"] = 0.5;  // neither off nor > 1
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("strain_limit"), std::string::npos);
}

TEST(RecordingHeader, HeadersFromBeforeTheCandidateListReadAsRebuiltEveryPass) {
  nlohmann::json j = RecordingHeaderToJson(TestHeader());
  EXPECT_EQ(j["sim"]["self_collision_skin_m"], ClothSimOptions().self_collision_skin_m);
  EXPECT_GT(ClothSimOptions().self_collision_skin_m, 0);
  j["sim"].erase("self_collision_skin_m");
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sim.self_collision_skin_m, 0);
}

TEST(RecordingHeader, ContinuousCollisionsRoundTripAndOldHeadersReadAsWithout) {
  RecordingHeader h = TestHeader();
  h.sim.self_collision_ccd = true;
  h.sim.self_collision_ccd_separation_m = 0.002;
  nlohmann::json j = RecordingHeaderToJson(h);
  EXPECT_EQ(j["sim"]["self_collision_ccd"], true);
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "new.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->sim.self_collision_ccd);
  EXPECT_EQ(back->sim.self_collision_ccd_separation_m, 0.002);
  j["sim"].erase("self_collision_ccd");
  j["sim"].erase("self_collision_ccd_separation_m");
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_FALSE(back->sim.self_collision_ccd) << "the proximity pass alone, as it ran";
}

TEST(RecordingHeader, TheGraspHingeRoundTripsAndOldHeadersReadAsARigidPinch) {
  RecordingHeader h = TestHeader();
  ASSERT_TRUE(h.sim.grasp_hinge);
  nlohmann::json j = RecordingHeaderToJson(h);
  EXPECT_EQ(j["sim"]["grasp_hinge"], true);
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "new.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->sim.grasp_hinge);
  j["sim"].erase("grasp_hinge");
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_FALSE(back->sim.grasp_hinge) << "a rigid pinch, as the simulator that wrote it";
  j["sim"]["grasp_hinge"] = 1;  // not a boolean
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("grasp_hinge"), std::string::npos)
      << back.status().ToString();
}

TEST(RecordingHeader, TheTableContactChoiceRoundTripsAndOldHeadersReadAsBullets) {
  for (const char* name : {"own_table_contacts", "exact_table_contacts"}) {
    SCOPED_TRACE(name);
    RecordingHeader h = TestHeader();
    h.sim.own_table_contacts = true;
    h.sim.exact_table_contacts = std::string(name) == "exact_table_contacts";
    nlohmann::json j = RecordingHeaderToJson(h);
    EXPECT_EQ(j["sim"][name], true);
    StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "new.vrgrec");
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_TRUE(back->sim.own_table_contacts);
    EXPECT_EQ(back->sim.exact_table_contacts, h.sim.exact_table_contacts);
    j["sim"].erase("exact_table_contacts");
    if (std::string(name) == "own_table_contacts") j["sim"].erase("own_table_contacts");
    back = RecordingHeaderFromJson(j, "old.vrgrec");
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_FALSE(back->sim.exact_table_contacts)
        << "Bullet's field, as the simulator that wrote it";
    EXPECT_EQ(back->sim.own_table_contacts, std::string(name) == "exact_table_contacts");
    j["sim"][name] = "yes";  // not a boolean
    back = RecordingHeaderFromJson(j, "old.vrgrec");
    ASSERT_FALSE(back.ok());
    EXPECT_NE(back.status().message().find(name), std::string::npos) << back.status().ToString();
  }
}

TEST(RecordingHeader, HeadersFromBeforeTheBatchedLinkSolveReadAsStockBullet) {
  nlohmann::json j = RecordingHeaderToJson(TestHeader());
  EXPECT_EQ(j["sim"]["batched_links"], true);
  StatusOr<RecordingHeader> back = RecordingHeaderFromJson(j, "new.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->sim.batched_links);
  j["sim"].erase("batched_links");
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_FALSE(back->sim.batched_links)
      << "Bullet's own link solve, as the simulator that wrote it";
  j["sim"]["batched_links"] = 1;  // not a boolean
  back = RecordingHeaderFromJson(j, "old.vrgrec");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("batched_links"), std::string::npos)
      << back.status().ToString();
}

TEST(RecordingHeader, ErrorsNameTheField) {
  const nlohmann::json good = RecordingHeaderToJson(TestHeader());
  struct Case {
    std::function<void(nlohmann::json*)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json* j) { (*j)["format_version"] = 2; }, "'format_version'"},
      {[](nlohmann::json* j) { (*j)["task"] = "ironing"; }, "'task'"},
      {[](nlohmann::json* j) { (*j)["episode_id"] = "../../etc/passwd"; }, "'episode_id'"},
      {[](nlohmann::json* j) { j->erase("sim"); }, "'sim'"},
      {[](nlohmann::json* j) { (*j)["sim"]["substep_s"] = -1; }, "'sim'"},
      {[](nlohmann::json* j) { (*j)["garment"]["faces"][4] = 99999; }, "'garment.faces[4]'"},
      {[](nlohmann::json* j) { (*j)["garment"]["rest_positions"][0] = 0.5; },
       "'garment.content_hash'"},
      {[](nlohmann::json* j) { (*j)["category"] = "Shirt"; }, "'category'"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.edit(&j);
    StatusOr<RecordingHeader> h = RecordingHeaderFromJson(j, "take.vrgrec");
    ASSERT_FALSE(h.ok()) << c.field;
    EXPECT_NE(h.status().message().find("take.vrgrec: field " + c.field), std::string::npos)
        << h.status().message();
  }
}

TEST(Recording, WriteReadRandomAccess) {
  const std::string dir = ScratchDir("rec_rw");
  const std::string path = WriteTestRecording(dir, 30);
  auto r = RecordingReader::Open(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE((*r)->complete());
  EXPECT_FALSE((*r)->index_rebuilt());
  ASSERT_EQ((*r)->frames(), 30);
  EXPECT_EQ((*r)->episode_metrics()["coverage_final"], 0.5);
  const RecordingHeader h = TestHeader();
  for (int i : {17, 0, 29, 5}) {
    StatusOr<FrameRecord> f = (*r)->ReadFrame(i);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    const FrameRecord want = TestFrame(h, i);
    EXPECT_EQ(f->index, static_cast<uint32_t>(i));
    EXPECT_EQ(f->time_ns, want.time_ns);
    EXPECT_EQ(f->positions, want.positions);
    EXPECT_EQ(f->grip_vertex_ids[0], std::vector<int32_t>{-1});
    EXPECT_EQ(f->grip_vertex_ids[1], want.grip_vertex_ids[1]);
    EXPECT_EQ(f->events_json, want.events_json);
    ExpectHandEq(f->hands[1], QuantizeHand(want.hands[1]));
  }
  EXPECT_FALSE((*r)->ReadFrame(30).ok());
  int inputs = 0, frames = 0;
  ASSERT_TRUE((*r)->ForEach([&](const InputRecord* in, const FrameRecord* f) {
                    if (in) {
                      EXPECT_EQ(in->substep, 10 * inputs++);
                    }
                    if (f) {
                      EXPECT_EQ(f->index, static_cast<uint32_t>(frames++));
                    }
                    return Status::Ok();
                  })
                  .ok());
  EXPECT_EQ(inputs, 30);
  EXPECT_EQ(frames, 30);
  StatusOr<CheckReport> check = CheckRecording(path);
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems[0].message;
  EXPECT_TRUE(check->complete);
  EXPECT_EQ(check->frames, 30);
  // Never overwrites.
  EXPECT_FALSE(RecordingWriter::Create(path, h, {}).ok());
}

TEST(Recording, UnclosedFileIsReadableByScanning) {
  const std::string dir = ScratchDir("rec_unclosed");
  const std::string path = WriteTestRecording(dir, 20, /*close=*/false);
  auto r = RecordingReader::Open(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE((*r)->complete());
  EXPECT_TRUE((*r)->index_rebuilt());
  EXPECT_EQ((*r)->frames(), 20);
  StatusOr<CheckReport> check = CheckRecording(path);
  ASSERT_TRUE(check.ok());
  EXPECT_FALSE(check->ok());
  EXPECT_FALSE(check->complete);
  EXPECT_NE(check->problems.back().message.find("not closed cleanly"), std::string::npos);
}

TEST(Recording, FlippedByteIsLocatedAndRecoverSalvagesTheRest) {
  const std::string dir = ScratchDir("rec_flip");
  const std::string path = WriteTestRecording(dir, 25);
  std::unique_ptr<RecordingReader> r = RecordingReader::Open(path).value();
  const uint64_t frame7 = r->footer()["frame_offsets"][7].get<uint64_t>();
  r.reset();
  std::string bytes = Slurp(path);
  bytes[frame7 + 200] ^= 0x5a;  // inside frame 7's positions
  const std::string bad = dir + "/bad.vrgrec";
  Spit(bad, bytes);
  StatusOr<CheckReport> check = CheckRecording(bad);
  ASSERT_TRUE(check.ok());
  ASSERT_FALSE(check->ok());
  EXPECT_EQ(check->problems[0].offset, frame7);
  EXPECT_NE(check->problems[0].message.find("checksum mismatch"), std::string::npos);
  EXPECT_EQ(check->frames, 24);

  const std::string out = dir + "/recovered.vrgrec";
  StatusOr<RecoverReport> rec = RecoverRecording(bad, out);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->frames, 24);
  EXPECT_EQ(rec->inputs, 25);
  EXPECT_EQ(Slurp(bad), bytes);  // the original is untouched
  StatusOr<CheckReport> again = CheckRecording(out);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->ok()) << again->problems[0].message;
  auto rr = RecordingReader::Open(out);
  ASSERT_TRUE(rr.ok());
  EXPECT_EQ((*rr)->frames(), 24);
  EXPECT_EQ((*rr)->ReadFrame(7)->index, 8u);  // frame 7 is the one lost
  EXPECT_EQ((*rr)->episode_metrics()["coverage_final"], 0.5);
  // Never overwrites.
  EXPECT_FALSE(RecoverRecording(bad, out).ok());
  EXPECT_FALSE(RecoverRecording(out, out).ok());
}

TEST(Recording, TruncatedAnywhereRecoversEveryCompleteFrame) {
  const std::string dir = ScratchDir("rec_trunc");
  const std::string path = WriteTestRecording(dir, 12);
  std::unique_ptr<RecordingReader> r = RecordingReader::Open(path).value();
  std::vector<uint64_t> offsets = r->footer()["frame_offsets"].get<std::vector<uint64_t>>();
  r.reset();
  const std::string bytes = Slurp(path);
  const uint64_t header_end = offsets[0] - (16 + EncodeInput(TestInput(0)).size());
  ASSERT_GT(header_end, 16u);
  Rng rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const uint64_t cut = header_end + rng.UniformInt(bytes.size() - header_end);
    const std::string p = dir + "/cut" + std::to_string(trial) + ".vrgrec";
    Spit(p, bytes.substr(0, cut));
    int64_t complete_frames = 0;
    for (size_t i = 0; i < offsets.size(); ++i) {
      const uint64_t end = offsets[i] + 16 + EncodeFrame(TestFrame(TestHeader(), int(i))).size();
      complete_frames += end <= cut;
    }
    StatusOr<RecoverReport> rec = RecoverRecording(p, p + ".recovered");
    ASSERT_TRUE(rec.ok()) << rec.status().ToString();
    EXPECT_EQ(rec->frames, complete_frames) << "cut at " << cut;
  }
}

TEST(Recording, NonRecordingsAndBadVersionsAreNamed) {
  const std::string dir = ScratchDir("rec_bad");
  Spit(dir + "/text.vrgrec", "hello, this is not a recording at all");
  StatusOr<CheckReport> c = CheckRecording(dir + "/text.vrgrec");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("text.vrgrec: byte 0: not a VR-Garment recording"),
            std::string::npos)
      << c.status().message();
  const std::string original = Slurp(WriteTestRecording(dir, 2));
  std::string bytes = original;
  bytes[8] = 9;  // format version 9
  Spit(dir + "/v9.vrgrec", bytes);
  auto r = RecordingReader::Open(dir + "/v9.vrgrec");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("byte 8: format version 9 is not supported"),
            std::string::npos)
      << r.status().message();
  Spit(dir + "/short.vrgrec", original.substr(0, 100));
  r = RecordingReader::Open(dir + "/short.vrgrec");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("byte 16"), std::string::npos) << r.status().message();
  EXPECT_FALSE(RecordingReader::Open(dir + "/missing.vrgrec").ok());
}

}  // namespace
}  // namespace vrg

namespace vrg {
namespace {

TEST(RecordingJson, PhaseNamesReadsThePhaseEventsInOrder) {
  EXPECT_EQ(PhaseNames(R"([{"type": "grasp", "hand": "left"}, {"type": "phase", "name": "settle"},
                           {"type": "phase", "name": "fold up-down"}])"),
            (std::vector<std::string>{"settle", "fold up-down"}));
  EXPECT_TRUE(PhaseNames("[]").empty());
  EXPECT_TRUE(PhaseNames("not json").empty());
  EXPECT_TRUE(PhaseNames(R"({"type": "phase"})").empty());
}

}  // namespace
}  // namespace vrg
