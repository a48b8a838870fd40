#include "recording/record_format.h"

#include <zlib.h>

#include <cmath>
#include <cstring>

namespace vrg {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .vrgrec codecs assume little-endian");

const char* RecordTypeName(uint32_t type) {
  switch (static_cast<RecordType>(type)) {
    case RecordType::kHeader:
      return "header";
    case RecordType::kInput:
      return "input";
    case RecordType::kFrame:
      return "frame";
    case RecordType::kFooter:
      return "footer";
  }
  return "unknown";
}

// ---- framing

uint32_t RecordCrc(uint32_t type, std::string_view payload) {
  unsigned char head[8];
  const uint32_t length = static_cast<uint32_t>(payload.size());
  std::memcpy(head, &type, 4);
  std::memcpy(head + 4, &length, 4);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, head, 8);
  // zlib's length argument is 32-bit; payloads are below kMaxRecordPayload.
  crc =
      crc32(crc, reinterpret_cast<const Bytef*>(payload.data()), static_cast<uInt>(payload.size()));
  return static_cast<uint32_t>(crc);
}

void AppendRecord(RecordType type, std::string_view payload, std::string* out) {
  ByteWriter w(out);
  const uint32_t t = static_cast<uint32_t>(type);
  w.U32(kRecordSync);
  w.U32(t);
  w.U32(static_cast<uint32_t>(payload.size()));
  w.U32(RecordCrc(t, payload));
  w.Raw(payload.data(), payload.size());
}

std::string EncodePreamble() {
  std::string s;
  ByteWriter w(&s);
  w.Raw(kRecordingMagic, 8);
  w.U32(kRecordingFormatVersion);
  w.U32(0);
  return s;
}

std::string EncodeTrailer(uint64_t footer_offset) {
  std::string s;
  ByteWriter w(&s);
  w.U64(footer_offset);
  w.Raw(kRecordingEndMagic, 8);
  return s;
}

// ---- hands

namespace {

void PackPose(const Rigid3d& pose, ByteWriter* w) {
  const Vec3d& t = pose.translation;
  const Quatd& q = pose.rotation;
  for (double v : {t.x, t.y, t.z, q.w, q.x, q.y, q.z}) w->F32(static_cast<float>(v));
}

Rigid3d UnpackPose(ByteCursor* r, const char* what) {
  float v[7];
  for (float& x : v) x = r->F32(what);
  Rigid3d pose;
  pose.translation = {v[0], v[1], v[2]};
  pose.rotation = {v[3], v[4], v[5], v[6]};
  return pose;
}

}  // namespace

void PackHand(const HandInput& hand, ByteWriter* w) {
  w->U8(hand.active ? 1 : 0);
  w->I64(hand.time_ns);
  PackPose(hand.world_from_wrist, w);
  for (const HandJointPose& j : hand.joints) {
    PackPose(j.world_from_joint, w);
    w->F32(static_cast<float>(j.radius_m));
    w->U8((j.position_valid ? 1 : 0) | (j.orientation_valid ? 2 : 0) | (j.tracked ? 4 : 0));
  }
}

HandInput UnpackHand(ByteCursor* r) {
  HandInput hand;
  const uint8_t flags = r->U8("hand.flags");
  if (flags > 1) r->Fail("hand.flags: unknown bits " + std::to_string(flags));
  hand.active = flags & 1;
  hand.time_ns = r->I64("hand.time_ns");
  hand.world_from_wrist = UnpackPose(r, "hand.world_from_wrist");
  for (HandJointPose& j : hand.joints) {
    j.world_from_joint = UnpackPose(r, "hand.joint.pose");
    j.radius_m = r->F32("hand.joint.radius_m");
    const uint8_t jf = r->U8("hand.joint.flags");
    if (jf > 7) r->Fail("hand.joint.flags: unknown bits " + std::to_string(jf));
    j.position_valid = jf & 1;
    j.orientation_valid = jf & 2;
    j.tracked = jf & 4;
  }
  return hand;
}

HandInput QuantizeHand(const HandInput& hand) {
  thread_local std::string s;  // keeps its capacity: called every substep while recording
  s.clear();
  ByteWriter w(&s);
  PackHand(hand, &w);
  ByteCursor r(s, 0, "record");
  return UnpackHand(&r);
}

// ---- input

std::string EncodeInput(const InputRecord& input) {
  std::string s;
  s.reserve(16 + 2 * kPackedHandSize);
  ByteWriter w(&s);
  w.I64(input.substep);
  w.I64(input.time_ns);
  for (const HandInput& h : input.hands) PackHand(h, &w);
  return s;
}

StatusOr<InputRecord> DecodeInput(std::string_view payload, uint64_t offset) {
  ByteCursor r(payload, offset, "record");
  InputRecord in;
  in.substep = r.I64("substep");
  in.time_ns = r.I64("time_ns");
  for (HandInput& h : in.hands) h = UnpackHand(&r);
  if (r.ok() && in.substep < 0) r.Fail("negative substep");
  if (r.ok() && r.remaining() != 0) r.Fail(std::to_string(r.remaining()) + " trailing bytes");
  if (!r.ok()) return Status::DataLoss("input record: " + r.error());
  return in;
}

// ---- frame

std::string EncodeFrame(const FrameRecord& f) {
  std::string s;
  s.reserve(64 + f.positions.size() * 12 + 2 * kPackedHandSize + f.events_json.size());
  ByteWriter w(&s);
  w.I64(f.time_ns);
  w.U32(f.index);
  w.I64(f.substep);
  w.U32(static_cast<uint32_t>(f.positions.size()));
  w.Raw(f.positions.data(), f.positions.size() * sizeof(Vec3f));
  for (const HandInput& h : f.hands) PackHand(h, &w);
  w.U8(f.headset.valid ? 1 : 0);
  PackPose(f.headset.world_from_head, &w);
  for (const std::vector<int32_t>& ids : f.grip_vertex_ids) {
    const bool free = ids.empty() || (ids.size() == 1 && ids[0] < 0);
    w.U8(free ? 0 : static_cast<uint8_t>(ids.size()));
    if (!free) {
      for (int32_t id : ids) w.I32(id);
    }
  }
  w.U32(static_cast<uint32_t>(f.events_json.size()));
  w.Raw(f.events_json.data(), f.events_json.size());
  return s;
}

StatusOr<FrameRecord> DecodeFrame(std::string_view payload, uint64_t offset,
                                  int64_t expected_vertices) {
  static_assert(sizeof(Vec3f) == 12, "Vec3f must be three packed floats");
  ByteCursor r(payload, offset, "record");
  FrameRecord f;
  f.time_ns = r.I64("time_ns");
  f.index = r.U32("index");
  f.substep = r.I64("substep");
  const uint64_t count_at = r.offset();
  const uint32_t n = r.U32("vertex_count");
  if (r.ok() && expected_vertices >= 0 && n != expected_vertices) {
    r.FailAt(count_at, "vertex_count " + std::to_string(n) + " but the header's garment has " +
                           std::to_string(expected_vertices));
  }
  std::string_view pos;
  if (r.ok() && r.remaining() / 12 < n) {
    r.FailAt(count_at, "vertex_count " + std::to_string(n) + " does not fit the record");
  } else if (r.Bytes(static_cast<size_t>(n) * 12, "positions", &pos)) {
    f.positions.resize(n);
    std::memcpy(f.positions.data(), pos.data(), pos.size());
    for (uint32_t i = 0; i < n && r.ok(); ++i) {
      const Vec3f& p = f.positions[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        r.Fail("positions[" + std::to_string(i) + "] is not finite");
    }
  }
  for (HandInput& h : f.hands) h = UnpackHand(&r);
  const uint8_t hv = r.U8("headset.valid");
  if (hv > 1) r.Fail("headset.valid: expected 0 or 1, got " + std::to_string(hv));
  f.headset.valid = hv == 1;
  f.headset.world_from_head = UnpackPose(&r, "headset.world_from_head");
  for (std::vector<int32_t>& ids : f.grip_vertex_ids) {
    const uint8_t count = r.U8("grip.count");
    if (count > 8) r.Fail("grip.count " + std::to_string(count) + " > 8");
    ids.clear();
    for (uint8_t k = 0; k < count && r.ok(); ++k) {
      const int32_t id = r.I32("grip.vertex_id");
      if (r.ok() && (id < 0 || (expected_vertices >= 0 && id >= expected_vertices)))
        r.Fail("grip vertex id " + std::to_string(id) + " out of range");
      ids.push_back(id);
    }
    if (ids.empty()) ids.push_back(-1);
  }
  const uint32_t events_len = r.U32("events_length");
  std::string_view events;
  if (r.Bytes(events_len, "events", &events)) f.events_json.assign(events);
  if (r.ok() && r.remaining() != 0) r.Fail(std::to_string(r.remaining()) + " trailing bytes");
  if (!r.ok()) return Status::DataLoss("frame record: " + r.error());
  return f;
}

}  // namespace vrg
