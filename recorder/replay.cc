#include "recorder/replay.h"

#include <cmath>

#include "core/build_info.h"
#include "core/time.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

// The recording's input records as a pilot: before each substep it takes in the records stamped
// with that substep, the inputs as the hands from then on and the frames compared with the cloth
// as it stands; it ends after the last record.
class ReplayPilot : public Pilot {
 public:
  ReplayPilot(const RecordingReader& reader, ProgressReporter* progress, ReplayReport* report)
      : reader_(reader), cursor_(reader.FirstRecord()), progress_(progress), r_(report) {}

  StatusOr<PilotTurn> Next(const ClothState& state) override {
    PilotTurn turn;
    for (;;) {
      if (!pending_) {
        VRG_ASSIGN_OR_RETURN(pending_, reader_.NextRecord(&cursor_));
        if (!pending_) {
          turn.end = true;
          return turn;
        }
      }
      const int64_t substep = pending_->input ? pending_->input->substep : pending_->frame->substep;
      if (substep < state.substeps()) {
        return Status::DataLoss(reader_.path() + ": a record asks for substep " +
                                std::to_string(substep) + " after substep " +
                                std::to_string(state.substeps()));
      }
      if (substep > state.substeps()) break;
      if (pending_->input) {
        hands_ = pending_->input->hands;
        ++r_->inputs;
      } else {
        CompareFrame(*pending_->frame, state);
      }
      pending_.reset();
    }
    turn.hands = hands_;
    return turn;
  }

  // A re-recorded replay keeps the recording's start coverage (its footer's), when it has one.
  void Finish(const ClothState& state, EpisodeResult* r) override {
    const nlohmann::json metrics = reader_.episode_metrics();
    if (metrics.is_object() && metrics.contains("coverage_start") &&
        metrics["coverage_start"].is_number()) {
      r->coverage_start = metrics["coverage_start"].get<double>();
    }
  }

 private:
  void CompareFrame(const FrameRecord& f, const ClothState& state) {
    double frame_max = 0;
    bool identical = true;
    const std::vector<Vec3d>& x = state.positions();
    for (size_t i = 0; i < x.size(); ++i) {
      const Vec3f sim = ToFloat(x[i]);
      const Vec3f& rec = f.positions[i];
      identical &= sim.x == rec.x && sim.y == rec.y && sim.z == rec.z;
      frame_max = std::max(frame_max, Norm(ToDouble(sim) - ToDouble(rec)));
    }
    if (!identical && r_->first_divergent_frame < 0) r_->first_divergent_frame = r_->frames;
    r_->bit_identical &= identical;
    r_->max_divergence_m = std::max(r_->max_divergence_m, frame_max);
    sum_frame_max_ += frame_max;
    ++r_->frames;
    r_->mean_divergence_m = sum_frame_max_ / static_cast<double>(r_->frames);
    if (progress_) progress_->Advance();
  }

  const RecordingReader& reader_;
  RecordingReader::Cursor cursor_;
  ProgressReporter* progress_;
  ReplayReport* r_;
  std::optional<RecordingReader::Record> pending_;  // read, not yet due
  std::array<HandInput, 2> hands_{};
  double sum_frame_max_ = 0;
};

}  // namespace

nlohmann::json ReplayReport::ToJson() const {
  return {{"frames", frames},
          {"inputs", inputs},
          {"substeps", substeps},
          {"bit_identical", bit_identical},
          {"max_divergence_m", max_divergence_m},
          {"mean_divergence_m", mean_divergence_m},
          {"first_divergent_frame", first_divergent_frame},
          {"same_build", same_build},
          {"recorded_git_hash", recorded_git_hash}};
}

StatusOr<ReplayReport> ReplayRecording(const std::string& path, SubstepRunner* runner,
                                       ProgressReporter* progress) {
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordingReader> reader, RecordingReader::Open(path));
  const RecordingHeader& h = reader->header();
  StatusOr<SimModel> model_or = CompileSimModel(h.garment, h.sim);
  if (!model_or.ok()) return model_or.status().WithContext(path + ": header garment/sim");
  const SimModel model = std::move(*model_or);
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ClothState> state,
                       ClothState::Create(model, h.world_from_canonical));
  SubstepRunner plain;
  if (!runner) runner = &plain;

  ReplayReport r;
  r.recorded_git_hash = h.git_hash;
  r.same_build =
      h.git_hash == GetBuildInfo().git_hash && h.git_hash.find("dirty") == std::string::npos;
  ReplayPilot pilot(*reader, progress, &r);
  EpisodeResult episode;
  episode.task = ParseTask(h.task).value_or(Task::kFolding);
  episode.vertices = static_cast<int64_t>(model.rest.size());
  EpisodeLoopOptions loop;
  loop.intersection_check_s = 0;  // the divergence is what a replay measures
  VRG_RETURN_IF_ERROR(
      RunEpisodeLoop(model, state.get(), &pilot, runner, MonotonicNowNs(), std::move(episode), loop)
          .status());
  r.substeps = state->substeps();
  return r;
}

}  // namespace vrg
