#include "recorder/episode_recorder.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include "core/build_info.h"
#include "core/options.h"
#include "sim/cloth/bullet_cloth.h"
#include "sim/episodes/episode_json.h"

namespace vrg {

Status EpisodeRecorderOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(!path.empty(), "EpisodeRecorderOptions.path", "is empty"));
  VRG_RETURN_IF_ERROR(CheckOption(IsSafeName(episode_id), "EpisodeRecorderOptions.episode_id",
                                  "must be 1-96 characters of [A-Za-z0-9_-]"));
  VRG_RETURN_IF_ERROR(CheckOption(task == "flattening" || task == "folding",
                                  "EpisodeRecorderOptions.task", "must be flattening or folding"));
  VRG_RETURN_IF_ERROR(CheckOption(frame_rate_hz > 0 && frame_rate_hz <= 240,
                                  "EpisodeRecorderOptions.frame_rate_hz", "must be in (0, 240]"));
  VRG_RETURN_IF_ERROR(writer.Check());
  return gestures.Check();
}

std::string IsoUtc(int64_t unix_ns) {
  const std::time_t t = static_cast<std::time_t>(unix_ns / kNsPerS);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

HeadsetPose ScriptedHeadset(const ClothSimOptions& sim) {
  HeadsetPose h;
  h.valid = true;
  const Vec3d eye(0, sim.table_top_m + 1.05, -0.5 * sim.table_size_z_m - 0.2);
  const Vec3d target(0, sim.table_top_m, 0);
  const Vec3d d = (target - eye) / Norm(target - eye);
  // The head's -z (OpenXR view direction) turned onto d: yaw about y, then pitch about x.
  const double yaw = std::atan2(-d.x, -d.z);
  const double pitch = std::asin(d.y);
  h.world_from_head.rotation =
      Quatd::FromAxisAngle({0, 1, 0}, yaw) * Quatd::FromAxisAngle({1, 0, 0}, pitch);
  h.world_from_head.translation = eye;
  return h;
}

EpisodeRecorder::EpisodeRecorder(EpisodeRecorderOptions options, Clock* clock)
    : o_(std::move(options)), clock_(clock), gestures_(o_.gestures) {}

EpisodeRecorder::~EpisodeRecorder() = default;

Status EpisodeRecorder::Begin(const SimModel& model, const ClothState& state) {
  VRG_RETURN_IF_ERROR(o_.Check());
  if (o_.real_time && !clock_) return Status::InvalidArgument("real-time recording needs a clock");
  model_ = &model;
  const BuildInfo& b = GetBuildInfo();
  RecordingHeader h;
  h.software_version = b.version;
  h.git_hash = b.git_hash;
  h.build_type = b.build_type;
  h.compiler = b.compiler;
  h.bullet_version = BulletVersion();
  h.episode_id = o_.episode_id;
  h.task = o_.task;
  h.garment = model.garment;
  h.sim = model.options;
  h.world_from_canonical = state.world_from_canonical();
  h.seed = o_.seed;
  h.frame_rate_hz = o_.frame_rate_hz;
  h.input_source = o_.input_source;
  h.devices = o_.devices;
  h.pilot_id = o_.pilot_id;
  h.wall_clock_start_unix_ns = o_.wall_clock_unix_ns
                                   ? *o_.wall_clock_unix_ns
                                   : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                         std::chrono::system_clock::now().time_since_epoch())
                                         .count();
  h.wall_clock_start = IsoUtc(h.wall_clock_start_unix_ns);
  if (o_.real_time) {
    // Live: simulated time runs with the clock from now on, so the anchor is the clock now.
    pace_start_ns_ = clock_->NowNs() - state.time_ns();
    o_.monotonic_anchor_ns = pace_start_ns_;
  }
  h.monotonic_anchor_ns = o_.monotonic_anchor_ns;
  VRG_ASSIGN_OR_RETURN(writer_, RecordingWriter::Create(o_.path, h, o_.writer));
  next_frame_ns_ = state.time_ns();
  return LogFrame(state);  // frame 0: the initial state
}

void EpisodeRecorder::AddEvent(nlohmann::json event) {
  pending_events_.push_back(std::move(event));
}

void EpisodeRecorder::DeviceEvent(const std::string& type, const std::string& device,
                                  const std::string& detail, int64_t clock_ns) {
  nlohmann::json e = {{"time_ns", clock_ns}, {"type", type}, {"device", device}};
  if (!detail.empty()) e["reason"] = detail;
  AddEvent(std::move(e));
}

void EpisodeRecorder::DeviceGap(const std::string& device, int64_t duration_ns,
                                const std::string& why, int64_t clock_ns) {
  AddEvent({{"time_ns", clock_ns},
            {"type", "device_gap"},
            {"device", device},
            {"duration_ns", duration_ns},
            {"reason", why}});
}

void EpisodeRecorder::Phase(const std::string& name, int64_t time_ns) {
  AddEvent({{"time_ns", o_.monotonic_anchor_ns + time_ns}, {"type", "phase"}, {"name", name}});
}

Status EpisodeRecorder::Substep(const SimModel& model, const std::array<HandInput, 2>& hands,
                                ClothState* state) {
  if (!writer_) return Status::Internal("EpisodeRecorder::Substep before Begin");
  // Round to the file's precision first: the simulator sees exactly what replay will feed it.
  std::array<HandInput, 2> q = {QuantizeHand(hands[0]), QuantizeHand(hands[1])};
  // Packed into a buffer that keeps its capacity (no allocation per substep on the VR loop).
  std::string& packed = packed_scratch_;
  packed.clear();
  ByteWriter w(&packed);
  PackHand(q[0], &w);
  PackHand(q[1], &w);
  if (packed != last_packed_hands_ || state->substeps() == 0) {
    InputRecord in;
    in.substep = state->substeps();
    in.time_ns = o_.monotonic_anchor_ns + state->time_ns();
    in.hands = q;
    VRG_RETURN_IF_ERROR(writer_->AppendInput(in));
    last_packed_hands_.swap(packed);
  }
  last_hands_ = q;
  VRG_RETURN_IF_ERROR(Step(model, q, state));
  for (const SimEvent& e : state->events()) {
    nlohmann::json j = SimEventJson(e);
    j.erase("time_s");
    j["time_ns"] = o_.monotonic_anchor_ns + e.time_ns;
    AddEvent(std::move(j));
  }
  const SessionCommand c = gestures_.Update(q, state->time_ns());
  if (c != SessionCommand::kNone) {
    commands_.push_back(c);
    AddEvent({{"time_ns", o_.monotonic_anchor_ns + state->time_ns()},
              {"type", "gesture"},
              {"command", SessionCommandName(c)}});
  }
  if (state->time_ns() >= next_frame_ns_) VRG_RETURN_IF_ERROR(LogFrame(*state));
  if (o_.real_time) clock_->SleepUntilNs(pace_start_ns_ + state->time_ns());
  return Status::Ok();
}

Status EpisodeRecorder::LogFrame(const ClothState& state) {
  FrameRecord f;
  f.time_ns = o_.monotonic_anchor_ns + state.time_ns();
  f.substep = state.substeps();
  f.positions.reserve(state.positions().size());
  for (const Vec3d& p : state.positions()) f.positions.push_back(ToFloat(p));
  f.hands = last_hands_;
  if (headset_) {
    f.headset = *headset_;
  } else {
    f.headset = ScriptedHeadset(model_->options);
    if (o_.input_source != "scripted") f.headset.valid = false;  // no headset data
  }
  f.grip_vertex_ids = {state.GripVertexIds(HandSide::kLeft), state.GripVertexIds(HandSide::kRight)};
  f.events_json = pending_events_.dump();
  pending_events_ = nlohmann::json::array();
  VRG_RETURN_IF_ERROR(writer_->AppendFrame(std::move(f)));
  last_frame_substep_ = state.substeps();
  // The next frame is due one period after this one's slot (no drift from substep rounding).
  const int64_t period = SecondsToNs(1.0 / o_.frame_rate_hz);
  while (next_frame_ns_ <= state.time_ns()) next_frame_ns_ += period;
  if (on_frame) on_frame(writer_->frames() - 1);
  return Status::Ok();
}

Status EpisodeRecorder::End(const SimModel& model, const ClothState& state,
                            const EpisodeResult& result) {
  return Finish(state, EpisodeMetricsJson(result));
}

Status EpisodeRecorder::Finish(const ClothState& state, const nlohmann::json& episode_metrics) {
  if (!writer_) return Status::Internal("EpisodeRecorder::Finish before Begin");
  if (last_frame_substep_ != state.substeps() || pending_events_.size() > 0)
    VRG_RETURN_IF_ERROR(LogFrame(state));
  return writer_->Close(episode_metrics);
}

}  // namespace vrg
