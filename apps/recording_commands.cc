// `vrgarment record`, `vrgarment replay` and `vrgarment recording info|check|recover|dump`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "core/progress.h"
#include "recorder/replay.h"
#include "recorder/session.h"
#include "recording/recording_check.h"
#include "recording/recording_json.h"
#include "recording/recording_reader.h"
#include "sim/episodes/preview.h"

namespace vrg {
namespace {

// ---- record

struct RecordArgs {
  std::string task = "folding";
  std::string category = "Tshirt";
  int instances = 1;
  uint64_t seed = 0;
  std::vector<std::string> garments;
  std::string pilot = "scripted";  // --input
  std::string pilot_id;
  double quiet_end_s = LiveEpisodeOptions().quiet_end_s;
  std::string hid_capture;
  double glove_scale = 1.0;
  double max_seconds = LiveEpisodeOptions().max_seconds;
  double wait_s = LiveEpisodeOptions().wait_for_data_s;
  std::string out = "recordings";
  int vertices = 2000;
  double rate = 25;
  std::vector<std::string> set;  // NAME=VALUE simulator overrides
  bool json = false;
};

std::string MetricsLine(const nlohmann::json& m) {
  if (!m.is_object()) return "";
  char buf[256];
  std::string s;
  if (m.contains("coverage_start")) {
    std::snprintf(buf, sizeof(buf), "coverage %.2f -> %.2f", m["coverage_start"].get<double>(),
                  m["coverage_final"].get<double>());
    s += buf;
  }
  if (m.contains("fold_pair_distance_cm") && !m["fold_pair_distance_cm"].empty()) {
    s += ", fold pairs";
    for (const auto& d : m["fold_pair_distance_cm"]) {
      std::snprintf(buf, sizeof(buf), " %.1f", d.get<double>());
      s += buf;
    }
    s += " cm";
  }
  if (m.contains("sanity_ok")) {
    s += m["sanity_ok"].get<bool>() ? ", sanity ok" : ", SANITY FAILED:";
    if (!m["sanity_ok"].get<bool>()) {
      for (const auto& f : m["sanity_flags"]) s += " " + f.get<std::string>();
    }
  }
  return s;
}

int RunRecord(const RecordArgs& a) {
  SessionOptions o;
  o.task = *ParseTask(a.task);
  o.out_dir = a.out;
  o.pilot = a.pilot;
  o.pilot_id = !a.pilot_id.empty() ? a.pilot_id : a.pilot == "scripted" ? "scripted" : "volunteer";
  o.live.quiet_end_s = a.quiet_end_s;
  o.hid_capture = a.hid_capture;
  o.glove_scale = a.glove_scale;
  o.live.max_seconds = a.max_seconds;
  o.live.wait_for_data_s = a.wait_s;
  o.target_vertices = a.vertices;
  o.frame_rate_hz = a.rate;
  o.overrides = a.set;
  const Category category = *ParseCategory(a.category);
  if (a.garments.empty()) {
    for (int i = 0; i < a.instances; ++i)
      o.queue.push_back({category, a.seed + static_cast<uint64_t>(i), ""});
  } else {
    for (const std::string& g : a.garments) o.queue.push_back({category, a.seed, g});
  }
  // Reproducible builds' convention: a fixed wall-clock start makes recordings bit-identical.
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(epoch, &end, 10);
    if (!end || *end != '\0' || v < 0)
      return ReportError(std::string("SOURCE_DATE_EPOCH: expected Unix seconds, got \"") + epoch +
                         "\"");
    o.wall_clock_unix_ns = static_cast<int64_t>(v) * 1'000'000'000LL;
  }
  int failed = 0;
  // Frames recorded so far in the current episode (its length is the pilot's to decide).
  std::unique_ptr<ProgressReporter> progress;
  auto on_frame = [&](int64_t) {
    if (a.json) return;
    if (!progress) {
      progress = std::make_unique<ProgressReporter>("record " + a.task + " " + a.category,
                                                    ProgressReporter::kUnknownTotal, "frames");
    }
    progress->Advance();
  };
  StatusOr<std::vector<EpisodeOutcome>> r = RunSession(
      o,
      [&](const EpisodeOutcome& e, int index, int total) {
        progress.reset();  // its last line
        failed += e.status == "failed";
        if (a.json) {
          std::cout << e.ToJson().dump() << std::endl;
          return;
        }
        std::printf("[%d/%d] %s: ", index + 1, total, e.episode_id.c_str());
        if (e.status == "failed") {
          std::printf("FAILED: %s\n", e.error.c_str());
        } else {
          std::printf("%s %lld frames, %.1f MB in %.1f s; %s -> %s\n", e.status.c_str(),
                      static_cast<long long>(e.frames), 1e-6 * static_cast<double>(e.bytes),
                      e.wall_s, MetricsLine(e.metrics).c_str(), e.path.c_str());
        }
        if (!e.moved_aside.empty())
          std::printf("  an unfinished earlier take was kept as %s\n", e.moved_aside.c_str());
        std::fflush(stdout);
      },
      on_frame);
  progress.reset();
  if (!r.ok()) return ReportError(r.status().message());
  if (failed > 0)
    return ReportError(std::to_string(failed) + " episode(s) failed; see " + a.out +
                       "/session.jsonl");
  return 0;
}

// ---- replay

int RunReplay(const std::string& file, bool json) {
  StatusOr<std::unique_ptr<RecordingReader>> reader = RecordingReader::Open(file);
  if (!reader.ok()) return ReportError(reader.status().message());
  ProgressReporter progress(
      "replay", (*reader)->frames(), "frames",
      {json ? ProgressReporter::Mode::kQuiet : ProgressReporter::Mode::kAuto});
  reader->reset();
  StatusOr<ReplayReport> r = ReplayRecording(file, nullptr, &progress);
  progress.Finish();
  if (!r.ok()) return ReportError(r.status().message());
  const bool lost_inputs = r->missing_inputs_frame >= 0;
  const bool problem = lost_inputs || (r->same_build && !r->bit_identical);
  if (json) {
    std::cout << r->ToJson().dump(2) << "\n";
  } else {
    std::printf("%s: re-simulated %lld substeps from %lld input records, compared %lld frames\n",
                file.c_str(), static_cast<long long>(r->substeps),
                static_cast<long long>(r->inputs), static_cast<long long>(r->frames));
    if (lost_inputs) {
      std::fprintf(stderr,
                   "vrgarment: error: %s: the recording lacks the records between byte %llu and "
                   "byte %llu%s, before frame %lld: replayed and compared the %lld frames before "
                   "it, %s\n",
                   file.c_str(), static_cast<unsigned long long>(r->missing_inputs_from),
                   static_cast<unsigned long long>(r->missing_inputs_to),
                   r->missing_inputs_in_source ? " of the file it was recovered from" : "",
                   static_cast<long long>(r->missing_inputs_frame),
                   static_cast<long long>(r->frames),
                   r->bit_identical ? "bit-identical" : "with divergence");
    } else if (r->bit_identical) {
      std::printf("  bit-identical to the recording\n");
    } else {
      std::printf("  diverges from frame %lld: max %.3g m, mean of per-frame max %.3g m%s\n",
                  static_cast<long long>(r->first_divergent_frame), r->max_divergence_m,
                  r->mean_divergence_m,
                  r->same_build ? " (same build: this is a bug)"
                                : " (recorded by another build; some drift is expected)");
    }
  }
  return problem ? 1 : 0;
}

// ---- recording info|check|recover|dump

int RunInfo(const std::string& file, bool json) {
  StatusOr<std::unique_ptr<RecordingReader>> reader = RecordingReader::Open(file);
  if (!reader.ok()) return ReportError(reader.status().message());
  const RecordingReader& r = **reader;
  const RecordingHeader& h = r.header();
  StatusOr<nlohmann::json> info = RecordingInfoJson(r);
  if (!info.ok()) return ReportError(info.status().message());
  nlohmann::json& j = *info;
  j["path"] = file;
  const double duration_s = j["duration_s"].get<double>();
  if (json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %s %s, episode %s (seed %llu)\n", file.c_str(), h.task.c_str(),
              CategoryName(h.garment.category), h.episode_id.c_str(),
              static_cast<unsigned long long>(h.seed));
  std::printf(
      "  %lld frames at %.0f Hz, %.2f s, %lld vertices, %.1f MB%s\n",
      static_cast<long long>(r.frames()), h.frame_rate_hz, duration_s,
      static_cast<long long>(h.garment.vertex_count()), 1e-6 * static_cast<double>(r.file_size()),
      r.complete() ? ""
                   : "  [NOT CLOSED CLEANLY: index rebuilt by scanning; run `recording recover`]");
  std::printf("  pilot %s via %s, started %s, vrgarment %s (git %s), Bullet %s\n",
              h.pilot_id.c_str(), h.input_source.c_str(), h.wall_clock_start.c_str(),
              h.software_version.c_str(), h.git_hash.c_str(), h.bullet_version.c_str());
  const std::string m = MetricsLine(r.episode_metrics());
  if (!m.empty()) std::printf("  %s\n", m.c_str());
  const nlohmann::json& si = j["self_intersection"];
  std::printf(
      "  self-intersection: %lld of %lld frames have intersecting edges (most %lld, last %lld)\n",
      static_cast<long long>(si["frames_with_any"].get<int64_t>()),
      static_cast<long long>(si["frames"].get<int64_t>()),
      static_cast<long long>(si["max_intersecting_edges"].get<int64_t>()),
      static_cast<long long>(si["final_intersecting_edges"].get<int64_t>()));
  return 0;
}

int RunCheck(const std::string& file, bool json) {
  StatusOr<CheckReport> c = CheckRecording(file);
  if (!c.ok()) {
    if (json) {
      std::cout << nlohmann::json({{"path", file}, {"ok", false}, {"error", c.status().message()}})
                       .dump(2)
                << "\n";
    }
    return ReportError(c.status().message());
  }
  if (json) {
    nlohmann::json j = c->ToJson();
    j["path"] = file;
    std::cout << j.dump(2) << "\n";
  } else {
    for (const ScanProblem& p : c->problems) {
      // Some messages already name the file, and the decoder's start with "byte N:".
      std::string m = p.message;
      if (m.rfind(file + ": ", 0) == 0) m = m.substr(file.size() + 2);
      if (m.rfind("byte ", 0) != 0) m = "byte " + std::to_string(p.offset) + ": " + m;
      std::fprintf(stderr, "%s: %s\n", file.c_str(), m.c_str());
    }
    std::printf("%s: %s, %lld intact frames, %lld input records\n", file.c_str(),
                c->ok() ? "ok" : (std::to_string(c->problems.size()) + " problem(s)").c_str(),
                static_cast<long long>(c->frames), static_cast<long long>(c->inputs));
  }
  return c->ok() ? 0 : 1;
}

int RunRecover(const std::string& file, std::string out, bool json) {
  if (out.empty()) {
    const std::string ext = ".vrgrec";
    const std::string stem =
        file.size() > ext.size() && file.compare(file.size() - ext.size(), ext.size(), ext) == 0
            ? file.substr(0, file.size() - ext.size())
            : file;
    out = stem + ".recovered.vrgrec";
  }
  StatusOr<RecoverReport> r = RecoverRecording(file, out);
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    nlohmann::json j = r->ToJson();
    j["path"] = file;
    j["out"] = out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf(
        "%s: recovered %lld frames and %lld input records into %s (%llu damaged bytes skipped)\n",
        file.c_str(), static_cast<long long>(r->frames), static_cast<long long>(r->inputs),
        out.c_str(), static_cast<unsigned long long>(r->damaged_bytes));
  }
  return 0;
}

int RunDump(const std::string& file, bool header, bool inputs, bool no_vertices) {
  StatusOr<std::unique_ptr<RecordingReader>> reader = RecordingReader::Open(file);
  if (!reader.ok()) return ReportError(reader.status().message());
  if (header)
    std::cout << nlohmann::json({{"record", "header"}, {"header", (*reader)->header_json()}}).dump()
              << "\n";
  const Status s = (*reader)->ForEach([&](const InputRecord* in, const FrameRecord* f) {
    if (in) {
      if (inputs) std::cout << InputRecordJson(*in).dump() << "\n";
      return Status::Ok();
    }
    std::cout << FrameRecordJson(*f, no_vertices).dump() << "\n";
    return Status::Ok();
  });
  if (!s.ok()) return ReportError(s.message());
  return 0;
}

// Frames at the start of each task phase ("settle", "fold left-right", ...) and the last frame.
int RunPreview(const std::string& file, const std::string& out) {
  StatusOr<std::unique_ptr<RecordingReader>> reader = RecordingReader::Open(file);
  if (!reader.ok()) return ReportError(reader.status().message());
  const RecordingReader& r = **reader;
  StatusOr<SimModel> model = CompileSimModel(r.header().garment, r.header().sim);
  if (!model.ok()) return ReportError(model.status().WithContext(file).message());
  // Each phase's first frame, and the last.
  std::vector<std::pair<int64_t, std::string>> picks;
  const Status s = r.ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (!f) return Status::Ok();
    for (const std::string& name : PhaseNames(f->events_json))
      if (name != "done") picks.push_back({f->index, name});
    return Status::Ok();
  });
  if (!s.ok()) return ReportError(s.message());
  if (r.frames() == 0) return ReportError(file + ": no frames");
  picks.push_back({r.frames() - 1, "end"});
  std::vector<std::vector<Vec3d>> frames;
  std::vector<std::string> captions;
  const int64_t t0_ns = r.header().monotonic_anchor_ns;
  for (const auto& [i, phase] : picks) {
    // Indices equal positions except in recovered files with gaps; read by position then.
    StatusOr<FrameRecord> f = r.ReadFrame(std::min<int64_t>(i, r.frames() - 1));
    if (!f.ok()) return ReportError(f.status().message());
    std::vector<Vec3d> x;
    for (const Vec3f& p : f->positions) x.push_back(ToDouble(p));
    frames.push_back(std::move(x));
    char caption[128];
    std::snprintf(caption, sizeof(caption), "frame %lld, %.2f s: %s", static_cast<long long>(i),
                  NsToSeconds(f->time_ns - t0_ns), phase.c_str());
    captions.push_back(caption);
  }
  const RecordingHeader& h = r.header();
  const std::string title = h.episode_id + " (" + h.task + ", " + CategoryName(h.garment.category) +
                            ", seed " + std::to_string(h.seed) + ", pilot " + h.pilot_id + ")";
  const Status w = WriteTopDownSheet(out, *model, frames, captions, title);
  if (!w.ok()) return ReportError(w.message());
  std::printf("%s: %zu top-down views (each phase start and the end) -> %s\n", file.c_str(),
              frames.size(), out.c_str());
  return 0;
}

// `record`.
void AddRecordCommand(CLI::App* app, int* exit_code) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* rec = app->add_subcommand(
      "record",
      "Record episodes: the pilot performs the task on each queued garment while every frame is "
      "logged to OUT/<episode_id>.vrgrec (resumable: complete episodes are skipped)");
  rec->add_option("--task,-t", a->task, "flattening or folding")
      ->capture_default_str()
      ->check(CLI::IsMember({"folding", "flattening"}));
  rec->add_option("--category,-c", a->category, "Garment category")
      ->capture_default_str()
      ->check(CLI::IsMember({"Tshirt", "Trousers", "Top", "Skirt"}));
  rec->add_option("--instances,-i", a->instances,
                  "Procedural garments to record: seeds SEED, SEED+1, ...")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  rec->add_option("--seed,-s", a->seed, "First garment/volunteer seed")->capture_default_str();
  rec->add_option("--garment", a->garments,
                  "Record these garment files (.glb/.gltf/.obj of --category) instead of "
                  "procedural ones; repeatable")
      ->check(CLI::ExistingFile);
  rec->add_option("--input", a->pilot,
                  "Who drives the hands: scripted (the scripted volunteer, faster than real "
                  "time), bridge:udp://HOST:PORT (live, in real time: hands from the pose "
                  "bridge, schemas/BRIDGE.md; an episode ends on the save gesture, after "
                  "--quiet-end s without data, or after --max-seconds; every datagram is "
                  "logged to OUT/session.vrgraw), vive+bridge:udp://HOST:PORT (the same, with "
                  "the headset's orientation from a Vive-family IMU over hidapi, its reports "
                  "logged too) or replay:FILE.vrgraw (a session's raw log replayed through the "
                  "same parsers and driver, bridge and headset IMU, faster than real time and "
                  "deterministically)")
      ->capture_default_str();
  rec->add_option("--hid-capture", a->hid_capture,
                  "With vive+bridge: serve the HID devices from this usbmon capture (and its "
                  ".usbdevs) instead of hidapi, to try the driver path without hardware")
      ->check(CLI::ExistingFile);
  rec->add_option("--glove-scale", a->glove_scale,
                  "Bridge: the wearer's hand size against the default skeleton that data gloves "
                  "are composed with (bone lengths and joint offsets x this; kept in the raw log "
                  "for replays)")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 2.0));
  rec->add_option("--quiet-end", a->quiet_end_s,
                  "Live: end the episode when no hand data came for this long (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  rec->add_option("--max-seconds", a->max_seconds, "Live: longest episode (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  rec->add_option("--wait", a->wait_s, "Live: how long to wait for the first hand data (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  rec->add_option("--pilot-id", a->pilot_id,
                  "Volunteer id stored in the header (default: scripted, or volunteer when "
                  "live)");
  rec->add_option("--out,-o", a->out, "Output folder")->capture_default_str();
  rec->add_option("--vertices,-n", a->vertices, "Procedural garment vertex budget")
      ->capture_default_str()
      ->check(CLI::Range(300, 20000));
  rec->add_option("--rate", a->rate, "Logged frames per second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 240.0));
  rec->add_option("--set", a->set,
                  "Override an option for every episode, NAME=VALUE (repeatable, as `simulate "
                  "--set`; simulator values are stored in each header)");
  rec->add_flag("--json", a->json, "One JSON line per episode instead of the progress line");
  rec->footer(
      "Set SOURCE_DATE_EPOCH (Unix seconds) to fix the wall-clock start stored in headers; two "
      "runs with the same inputs then give bit-identical files.");
  rec->callback([a, exit_code] { *exit_code = RunRecord(*a); });
}

// `replay`.
void AddReplayCommand(CLI::App* app, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* rep = app->add_subcommand(
      "replay",
      "Re-simulate a recording from its hand inputs and report the divergence from its stored "
      "meshes (bit-identical on the build that recorded it; exit 1 if that fails)");
  rep->add_option("file", *file, "Recording (.vrgrec)")->required();
  rep->add_flag("--json", *json, "Machine-readable report");
  rep->callback([file, json, exit_code] { *exit_code = RunReplay(*file, *json); });
}

// `recording info`.
void AddRecordingInfoCommand(CLI::App* recording, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = recording->add_subcommand("info", "Summarise a recording");
  info->add_option("file", *file, "Recording (.vrgrec)")->required();
  info->add_flag("--json", *json,
                 "Machine-readable: format_version, task, category, frames, duration_s, "
                 "vertices, complete, episode_metrics, ...");
  info->callback([file, json, exit_code] { *exit_code = RunInfo(*file, *json); });
}

// `recording check`.
void AddRecordingCheckCommand(CLI::App* recording, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* check = recording->add_subcommand(
      "check",
      "Validate every record and the header; name the byte offset of each problem "
      "(exit 1 if there is any)");
  check->add_option("file", *file, "Recording (.vrgrec)")->required();
  check->add_flag("--json", *json, "Machine-readable report");
  check->callback([file, json, exit_code] { *exit_code = RunCheck(*file, *json); });
}

// `recording recover`.
void AddRecordingRecoverCommand(CLI::App* recording, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* rec = recording->add_subcommand(
      "recover",
      "Write a NEW recording with every intact frame of a damaged or unfinished one "
      "(the original is never modified)");
  rec->add_option("file", *file, "Recording (.vrgrec)")->required();
  rec->add_option("--out,-o", *out,
                  "Output file (default: FILE.recovered.vrgrec; never overwritten)");
  rec->add_flag("--json", *json, "Machine-readable report");
  rec->callback([file, out, json, exit_code] { *exit_code = RunRecover(*file, *out, *json); });
}

// `recording dump`.
void AddRecordingDumpCommand(CLI::App* recording, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto header = std::make_shared<bool>(false);
  auto inputs = std::make_shared<bool>(false);
  auto no_vertices = std::make_shared<bool>(false);
  CLI::App* dump = recording->add_subcommand("dump", "Print frames as JSON lines");
  dump->add_option("file", *file, "Recording (.vrgrec)")->required();
  dump->add_flag("--header", *header, "Print the header first");
  dump->add_flag("--inputs", *inputs, "Also print the input records (hands fed to the simulator)");
  dump->add_flag("--no-vertices", *no_vertices,
                 "Omit vertices, hands and headset (ids and events only)");
  dump->callback([file, header, inputs, no_vertices, exit_code] {
    *exit_code = RunDump(*file, *header, *inputs, *no_vertices);
  });
}

// `recording preview`.
void AddRecordingPreviewCommand(CLI::App* recording, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* prev = recording->add_subcommand(
      "preview",
      "Write a PNG contact sheet of top-down views: each task phase's start and the end");
  prev->add_option("file", *file, "Recording (.vrgrec)")->required();
  prev->add_option("--out,-o", *out, "PNG to write")->required();
  prev->callback([file, out, exit_code] { *exit_code = RunPreview(*file, *out); });
}

}  // namespace

void AddRecordingCommands(CLI::App* app, int* exit_code) {
  AddRecordCommand(app, exit_code);
  AddReplayCommand(app, exit_code);
  CLI::App* recording = app->add_subcommand("recording", "Inspect, validate and repair recordings");
  recording->require_subcommand(1);
  AddRecordingInfoCommand(recording, exit_code);
  AddRecordingCheckCommand(recording, exit_code);
  AddRecordingRecoverCommand(recording, exit_code);
  AddRecordingDumpCommand(recording, exit_code);
  AddRecordingPreviewCommand(recording, exit_code);
}

}  // namespace vrg
