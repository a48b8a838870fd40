#include "recorder/session.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/options.h"
#include "devices/open_hand_source.h"
#include "recorder/session_controller.h"
#include "recording/recording_reader.h"
#include "sim/episodes/episode_json.h"
#include "sim/garment/garment_generator.h"
#include "sim/garment/garment_import.h"

namespace vrg {
namespace {

int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Appends JSON lines to OUT/session.jsonl, one write(2) each (O_APPEND: lines never interleave).
class SessionLog {
 public:
  Status Open(const std::string& path) {
    path_ = path;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::IoError(path + ": cannot open: " + std::strerror(errno));
    return Status::Ok();
  }
  ~SessionLog() {
    if (fd_ >= 0) ::close(fd_);
  }
  void Write(nlohmann::json line) {
    line["time"] = IsoUtc(WallNowNs());
    const std::string s = line.dump() + "\n";
    if (::write(fd_, s.data(), s.size()) != static_cast<ssize_t>(s.size())) {
      std::fprintf(stderr, "vrgarment: warning: %s: session log write failed: %s\n", path_.c_str(),
                   std::strerror(errno));
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

Status SessionOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(!queue.empty(), "SessionOptions.queue", "is empty"));
  VRG_RETURN_IF_ERROR(CheckOption(!out_dir.empty(), "SessionOptions.out_dir", "is empty"));
  if (pilot != "scripted") {
    const Status input = CheckHandSourceInput(pilot);
    if (!input.ok()) {
      return Status::InvalidArgument("SessionOptions.pilot: '" + pilot + "': expected scripted, " +
                                     HandSourceUsage() + " (" + input.message() + ")");
    }
    VRG_RETURN_IF_ERROR(live.Check());
  }
  VRG_RETURN_IF_ERROR(CheckOption(glove_scale >= 0.5 && glove_scale <= 2,
                                  "SessionOptions.glove_scale", "must be in [0.5, 2]"));
  VRG_RETURN_IF_ERROR(CheckOption(IsSafeName(pilot_id), "SessionOptions.pilot_id",
                                  "must be 1-96 characters of [A-Za-z0-9_-]"));
  VRG_RETURN_IF_ERROR(CheckOption(frame_rate_hz > 0 && frame_rate_hz <= 240,
                                  "SessionOptions.frame_rate_hz", "must be in (0, 240]"));
  VolunteerOptions volunteer;
  for (const std::string& assignment : overrides) {
    const Status st = SetVolunteerOption(assignment, &volunteer);
    if (!st.ok()) return Status::InvalidArgument("SessionOptions.overrides: " + st.message());
  }
  return writer.Check();
}

std::string EpisodeId(Task task, const QueueItem& item, const std::string& asset_hash) {
  char seed[32];
  std::snprintf(seed, sizeof(seed), "%06llu", static_cast<unsigned long long>(item.seed));
  std::string id = std::string(TaskName(task)) + "_" + CategoryName(item.category) + "_";
  if (!item.asset_path.empty()) {
    // asset_hash is "fnv1a64:<16 hex>"; keep 8 hex digits. None: the garment could not be read.
    const size_t colon = asset_hash.find(':');
    id += (asset_hash.empty() ? std::string("unreadable")
                              : asset_hash.substr(colon == std::string::npos ? 0 : colon + 1, 8)) +
          "_";
  }
  return id + seed;
}

namespace {

// Why a complete recording from an earlier run of the session may not stand for this episode as
// it would be recorded now ("" when it may): the same task, seed, frame rate, simulator options
// and garment (by content hash; a procedural one is generated to compare).
std::string ResumeMismatch(const RecordingHeader& h, const VolunteerOptions& vo, Task task,
                           double frame_rate_hz, const std::string& asset_hash) {
  auto differs = [](const std::string& field, const std::string& file, const std::string& now) {
    return field + ": " + file + " in the file, " + now + " now";
  };
  if (h.task != TaskName(task)) return differs("task", h.task, TaskName(task));
  if (h.seed != vo.garment.seed) {
    return differs("seed", std::to_string(h.seed), std::to_string(vo.garment.seed));
  }
  if (h.frame_rate_hz != frame_rate_hz) {
    return differs("frame_rate_hz", FormatNumber(h.frame_rate_hz), FormatNumber(frame_rate_hz));
  }
  const nlohmann::json was = ClothSimOptionsToJson(h.sim), now = ClothSimOptionsToJson(vo.sim);
  for (auto it = now.begin(); it != now.end(); ++it) {
    if (!was.contains(it.key()) || was[it.key()] != it.value()) {
      return differs("sim." + it.key(), was.value(it.key(), nlohmann::json()).dump(),
                     it.value().dump());
    }
  }
  std::string hash = asset_hash;
  if (hash.empty()) {
    StatusOr<GarmentAsset> g = MakeProceduralGarment(vo.garment);
    if (!g.ok()) return "garment: " + g.status().message();
    hash = GarmentContentHash(*g);
  }
  if (h.garment_hash != hash) {
    return differs("garment (content hash)", h.garment_hash, hash) + " (e.g. another --vertices)";
  }
  return "";
}

// The session's input as a hand source; a live one logs raw to OUT_DIR/session.vrgraw (or
// session-2.vrgraw, ... if that exists), and a 3-DoF headset sits at the scripted pilot's eye.
StatusOr<std::unique_ptr<OpenedHandSource>> OpenSessionInput(const SessionOptions& o) {
  HandSourceOptions h;
  h.input = o.pilot;
  h.glove_scale = o.glove_scale;
  h.hid_capture = o.hid_capture;
  h.raw_log_path = o.out_dir + "/session.vrgraw";
  for (int k = 2; Exists(h.raw_log_path); ++k) {
    h.raw_log_path = o.out_dir + "/session-" + std::to_string(k) + ".vrgraw";
  }
  const HeadsetPose eye = ScriptedHeadset(ClothSimOptions());
  h.eye_m = eye.world_from_head.translation;
  h.forward = eye.world_from_head.rotation.Rotate({0, 0, -1});
  return OpenHandSource(h);
}

// The volunteer's options for a queued garment: the task's defaults for its category, the
// session's overrides, and an imported asset (an import error is returned in `prepared`).
VolunteerOptions QueueItemOptions(const SessionOptions& o, const QueueItem& item,
                                  std::string* asset_hash, Status* prepared) {
  VolunteerOptions vo;
  vo.task = o.task;
  vo.garment.category = item.category;
  vo.garment.seed = item.seed;
  vo.garment.target_vertices = o.target_vertices;
  vo.sim = DefaultEpisodeSimOptions(item.category, o.task);
  for (const std::string& assignment : o.overrides) {
    // Checked in SessionOptions::Check(); a category's defaults cannot make one fail.
    (void)SetVolunteerOption(assignment, &vo);
  }
  if (!item.asset_path.empty()) {
    ImportOptions io;
    io.category = item.category;
    StatusOr<GarmentAsset> asset = LoadEpisodeGarment(item.asset_path, io);
    if (asset.ok()) {
      *asset_hash = GarmentContentHash(*asset);
      vo.asset = std::move(*asset);
    } else {
      *prepared = asset.status();
    }
  }
  return vo;
}

// Resume: a complete file of the same settings is kept and the episode skipped (true); a complete
// one of other settings fails the episode (never skipped nor overwritten); an incomplete one is
// moved aside.
bool ResumeExisting(const SessionOptions& o, const VolunteerOptions& vo,
                    const std::string& asset_hash, EpisodeOutcome* out, Status* prepared) {
  if (!prepared->ok() || !Exists(out->path)) return false;
  StatusOr<std::unique_ptr<RecordingReader>> existing = RecordingReader::Open(out->path);
  const bool complete = existing.ok() && (*existing)->complete();
  const std::string mismatch =
      complete ? ResumeMismatch((*existing)->header(), vo, o.task, o.frame_rate_hz, asset_hash)
               : "";
  if (complete && !mismatch.empty()) {
    *prepared = Status::InvalidArgument(out->path + ": recorded with other settings (" + mismatch +
                                        "); use another --out or move the file aside");
    return false;
  }
  if (complete) {
    out->status = "skipped";
    out->frames = (*existing)->frames();
    out->bytes = (*existing)->file_size();
    out->metrics = (*existing)->episode_metrics();
    return true;
  }
  for (int n = 1;; ++n) {
    const std::string aside =
        o.out_dir + "/" + out->episode_id + ".interrupted-" + std::to_string(n) + ".vrgrec";
    if (Exists(aside)) continue;
    if (::rename(out->path.c_str(), aside.c_str()) != 0) {
      *prepared = Status::IoError(
          out->path + ": cannot move the incomplete recording aside: " + std::strerror(errno));
    }
    out->moved_aside = aside;
    return false;
  }
}

// Records one episode into out->path: the scripted volunteer, or the live source's pilot.
void RecordEpisode(const SessionOptions& o, const QueueItem& item, const VolunteerOptions& vo,
                   OpenedHandSource* live, Clock* clock,
                   const std::function<void(int64_t)>& on_frame, EpisodeOutcome* out) {
  HandSource* live_source = live ? live->source.get() : nullptr;
  EpisodeRecorderOptions ro;
  ro.path = out->path;
  ro.episode_id = out->episode_id;
  ro.task = TaskName(o.task);
  ro.seed = item.seed;
  ro.frame_rate_hz = o.frame_rate_hz;
  ro.input_source = live ? live->kind : o.pilot;
  if (live_source) ro.devices = {live_source->description()};
  ro.pilot_id = o.pilot_id;
  ro.wall_clock_unix_ns = o.wall_clock_unix_ns;
  ro.writer = o.writer;
  ro.real_time = live_source != nullptr;
  EpisodeRecorder recorder(ro, live_source ? clock : nullptr);
  recorder.on_frame = on_frame;
  StatusOr<EpisodeResult> r = live_source
                                  ? RunLiveEpisode(vo, o.live, live_source, clock, &recorder)
                                  : RunEpisode(vo, &recorder);
  out->frames = recorder.frames();
  out->bytes = recorder.bytes();
  out->writer_ms_per_frame =
      out->frames > 0
          ? 1e-6 * static_cast<double>(recorder.writer_busy_ns()) / static_cast<double>(out->frames)
          : 0;
  if (r.ok()) {
    out->status = "recorded";
    out->metrics = EpisodeMetricsJson(*r);
    out->sim_s = r->sim_s;
  } else {
    out->status = "failed";
    out->error = r.status().message();
  }
}

// The session log's line for an episode, with the input's counters so far (bridge datagrams,
// loss, garbage, ring overflow; IMU samples, lost samples, gaps): cumulative over the session.
nlohmann::json EpisodeLogLine(const EpisodeOutcome& out, const HandSource* live_source) {
  nlohmann::json line = {{"event", "episode"},   {"episode_id", out.episode_id},
                         {"path", out.path},     {"status", out.status},
                         {"frames", out.frames}, {"bytes", out.bytes},
                         {"wall_s", out.wall_s}, {"metrics", out.metrics}};
  if (!out.error.empty()) line["error"] = out.error;
  if (!out.moved_aside.empty()) line["moved_aside"] = out.moved_aside;
  // The cloth passes through itself at the end: the recording is flagged, not dropped.
  if (out.metrics.is_object() && out.metrics.value("intersecting_edges", int64_t{0}) > 0) {
    line["self_intersecting"] = true;
  }
  if (live_source) {
    const nlohmann::json stats = live_source->StatsJson();
    if (!stats.is_null()) line["input_stats"] = stats;
  }
  return line;
}

// Opens the session's live input, if any, and logs it (and its warnings).
StatusOr<std::unique_ptr<OpenedHandSource>> OpenAndLogInput(const SessionOptions& o,
                                                            SessionLog* log) {
  if (o.pilot == "scripted") return std::unique_ptr<OpenedHandSource>();
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<OpenedHandSource> live, OpenSessionInput(o));
  for (const std::string& w : live->warnings) log->Write({{"event", "warning"}, {"message", w}});
  if (live->replayed) {
    log->Write({{"event", "replaying"}, {"input", live->source->description()}});
  } else {
    log->Write({{"event", "listening"},
                {"input", live->source->description()},
                {"raw_log", live->raw_log_path}});
  }
  return live;
}

}  // namespace

StatusOr<std::vector<EpisodeOutcome>> RunSession(
    const SessionOptions& o, const std::function<void(const EpisodeOutcome&, int, int)>& on_episode,
    const std::function<void(int64_t)>& on_frame) {
  VRG_RETURN_IF_ERROR(o.Check());
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return Status::IoError(o.out_dir + ": cannot create the output folder: " + ec.message());
  SessionLog log;
  VRG_RETURN_IF_ERROR(log.Open(o.out_dir + "/session.jsonl"));
  log.Write({{"event", "session_start"},
             {"task", TaskName(o.task)},
             {"pilot", o.pilot},
             {"pilot_id", o.pilot_id},
             {"queue", o.queue.size()}});
  // A live pilot's hands arrive through one source for the whole session, and every datagram
  // goes to the session's raw log; a replayed pilot's come from such a log, on a fake clock.
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<OpenedHandSource> live, OpenAndLogInput(o, &log));
  MonotonicClock monotonic_clock;
  FakeClock replay_clock(1'000'000'000);
  Clock* clock = live && live->replayed ? static_cast<Clock*>(&replay_clock) : &monotonic_clock;

  std::vector<EpisodeOutcome> outcomes;
  SessionController controller(static_cast<int>(o.queue.size()));
  const int total = controller.queue_size();
  while (controller.state() != SessionController::State::kFinished) {
    const int index = controller.current();
    const QueueItem& item = o.queue[index];
    const int64_t wall_start = MonotonicNowNs();
    EpisodeOutcome out;
    std::string asset_hash;
    Status prepared;
    const VolunteerOptions vo = QueueItemOptions(o, item, &asset_hash, &prepared);
    out.episode_id = EpisodeId(o.task, item, asset_hash);
    out.path = o.out_dir + "/" + out.episode_id + ".vrgrec";
    const bool skip = ResumeExisting(o, vo, asset_hash, &out, &prepared);
    // The pilot signs "start recording", performs the task, signs "save and next".
    controller.Apply(SessionCommand::kStartRecording);
    if (!skip && !prepared.ok()) {
      out.status = "failed";
      out.error = prepared.message();
    } else if (!skip) {
      RecordEpisode(o, item, vo, live.get(), clock, on_frame, &out);
    }
    controller.Apply(SessionCommand::kSaveAndNext);
    out.wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
    log.Write(EpisodeLogLine(out, live ? live->source.get() : nullptr));
    outcomes.push_back(out);
    if (on_episode) on_episode(out, index, total);
  }
  // Stop every device and the receiver (they append to the raw log), then close the log: a write
  // error (disk full) is reported, not lost.
  if (live) {
    const Status closed = live->Close();
    if (!closed.ok()) {
      log.Write({{"event", "warning"}, {"message", "raw device log: " + closed.message()}});
    }
  }
  int64_t failed = 0;
  for (const EpisodeOutcome& e : outcomes) failed += e.status == "failed";
  log.Write({{"event", "session_end"}, {"episodes", outcomes.size()}, {"failed", failed}});
  return outcomes;
}

nlohmann::json EpisodeOutcome::ToJson() const {
  return {{"episode_id", episode_id},  {"path", path},
          {"status", status},          {"error", error},
          {"frames", frames},          {"bytes", bytes},
          {"wall_s", wall_s},          {"writer_ms_per_frame", writer_ms_per_frame},
          {"episode_metrics", metrics}};
}

}  // namespace vrg
