#include "recorder/replay.h"

#include <cmath>

#include "core/build_info.h"
#include "core/byte_cursor.h"
#include "core/time.h"
#include "recording/record_format.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

// The recording's input records as a pilot: before each substep it takes in the records stamped
// with that substep, the inputs as the hands from then on and the frames compared with the cloth
// as it stands; it ends after the last record.
class ReplayPilot : public Pilot {
 public:
  ReplayPilot(const RecordingReader& reader, ProgressReporter* progress, ReplayReport* report)
      : reader_(reader), cursor_(reader.FirstRecord()), progress_(progress), r_(report) {
    // A recovered file's footer says where records went missing: the frames after the first gap
    // were simulated from inputs the file no longer has.
    const nlohmann::json& footer = reader.footer();
    if (footer.is_object() && footer.contains("recovered") && footer["recovered"].is_object()) {
      const nlohmann::json& gaps = footer["recovered"].value("gaps", nlohmann::json::array());
      if (gaps.is_array() && !gaps.empty() && gaps[0].is_object() &&
          gaps[0].value("before_frame", nlohmann::json()).is_number_integer()) {
        gap_frame_ = gaps[0]["before_frame"].get<int64_t>();
        gap_from_ = gaps[0].value("source_from", uint64_t{0});
        gap_to_ = gaps[0].value("source_to", uint64_t{0});
      }
    }
  }

  StatusOr<PilotTurn> Next(const ClothState& state) override {
    PilotTurn turn;
    for (;;) {
      if (stopped_) {
        turn.end = true;
        return turn;
      }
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
        after_last_input_ = pending_->offset;
      } else if (r_->frames == gap_frame_) {
        // Records were lost just before this frame (recover's footer): stop before it.
        r_->missing_inputs_frame = r_->frames;
        r_->missing_inputs_from = gap_from_;
        r_->missing_inputs_to = gap_to_;
        r_->missing_inputs_in_source = true;
        stopped_ = true;
        continue;
      } else if (!SameHands(pending_->frame->hands, hands_)) {
        // The hands this frame was taken with came from an input record that is not in the file.
        r_->missing_inputs_frame = r_->frames;
        r_->missing_inputs_from = after_last_input_;
        r_->missing_inputs_to = pending_->offset;
        stopped_ = true;
        continue;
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

  static bool SameHands(const std::array<HandInput, 2>& a, const std::array<HandInput, 2>& b) {
    std::string pa, pb;
    ByteWriter wa(&pa), wb(&pb);
    for (int h = 0; h < 2; ++h) PackHand(a[h], &wa), PackHand(b[h], &wb);
    return pa == pb;
  }

  const RecordingReader& reader_;
  RecordingReader::Cursor cursor_;
  bool stopped_ = false;
  uint64_t after_last_input_ = 0;  // offset of the last input record read
  int64_t gap_frame_ = -1;         // the first frame after a recovered file's first gap
  uint64_t gap_from_ = 0, gap_to_ = 0;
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
          {"missing_inputs_frame", missing_inputs_frame},
          {"missing_inputs_from", missing_inputs_from},
          {"missing_inputs_to", missing_inputs_to},
          {"missing_inputs_in_source", missing_inputs_in_source},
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
