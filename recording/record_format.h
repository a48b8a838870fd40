// The .vrgrec container, format version 1 (schemas/RECORDING.md is the contract; keep in sync):
//
//   preamble   8 bytes "VRGREC\r\n" (the CR-LF catches text-mode mangling, as PNG's does),
//              u32 format_version, u32 flags (0)
//   records    each: u32 sync 'VRGR' (0x52475256), u32 type, u32 payload_length,
//              u32 crc32 (zlib) over type, payload_length and the payload; then the payload
//   trailer    (only when closed cleanly) u64 offset of the footer record, 8 bytes "VRGEND\0\0"
//
// Record types: 1 header (JSON, first record, exactly once), 2 input (binary hand inputs fed to the
// simulator), 3 frame (binary logged frame), 4 footer (JSON: frame index, counts, episode
// metrics). All integers and floats little-endian. A reader scans records by their sync words, so
// one damaged record loses only itself.
//
// This file holds the framing and the binary payload codecs: pure functions over byte spans.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/byte_cursor.h"
#include "core/hand_pose.h"
#include "core/status.h"
#include "core/vec.h"

namespace vrg {

constexpr char kRecordingMagic[8] = {'V', 'R', 'G', 'R', 'E', 'C', '\r', '\n'};
constexpr char kRecordingEndMagic[8] = {'V', 'R', 'G', 'E', 'N', 'D', '\0', '\0'};
constexpr uint32_t kRecordingFormatVersion = 1;
constexpr uint32_t kRecordSync = 0x52475256;  // "VRGR" little-endian
constexpr size_t kPreambleSize = 16;
constexpr size_t kRecordHeaderSize = 16;
constexpr size_t kTrailerSize = 16;
constexpr uint32_t kMaxRecordPayload = 256u << 20;  // 256 MiB; larger lengths are corruption

enum class RecordType : uint32_t { kHeader = 1, kInput = 2, kFrame = 3, kFooter = 4 };
const char* RecordTypeName(uint32_t type);  // "header", ..., "unknown"

uint32_t RecordCrc(uint32_t type, std::string_view payload);
// Appends one framed record to `out`.
void AppendRecord(RecordType type, std::string_view payload, std::string* out);
std::string EncodePreamble();
std::string EncodeTrailer(uint64_t footer_offset);

// ---- binary payloads

// A hand as stored: float32 poses (the simulator is fed exactly these values, so replay is
// bit-identical). 895 bytes.
constexpr size_t kPackedHandSize = 1 + 8 + 28 + kNumHandJoints * 33;
void PackHand(const HandInput& hand, ByteWriter* w);
HandInput UnpackHand(ByteCursor* r);
// The hand as the simulator sees it after a round trip through the file.
HandInput QuantizeHand(const HandInput& hand);

// Input record: the hands fed to the simulator from substep `substep` on (until the next input).
struct InputRecord {
  int64_t substep = 0;
  int64_t time_ns = 0;  // monotonic
  std::array<HandInput, 2> hands;
};
std::string EncodeInput(const InputRecord& input);
StatusOr<InputRecord> DecodeInput(std::string_view payload, uint64_t offset);

// Frame record: what the renderer and the exporters read.
struct FrameRecord {
  int64_t time_ns = 0;           // monotonic (header's monotonic_anchor_ns + simulated time)
  uint32_t index = 0;            // 0, 1, 2, ... in the file
  int64_t substep = 0;           // simulator substeps done when the frame was taken
  std::vector<Vec3f> positions;  // garment vertices, world metres, y-up
  std::array<HandInput, 2> hands;
  HeadsetPose headset;
  std::array<std::vector<int32_t>, 2> grip_vertex_ids;  // per hand, closest first; {-1} when free
  std::string events_json;  // JSON array of the events since the previous frame
};
std::string EncodeFrame(const FrameRecord& frame);
// `expected_vertices` >= 0 checks the vertex count against the header.
StatusOr<FrameRecord> DecodeFrame(std::string_view payload, uint64_t offset,
                                  int64_t expected_vertices);

}  // namespace vrg
