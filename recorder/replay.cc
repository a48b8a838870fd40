#include "recorder/replay.h"

#include <cmath>

#include "core/build_info.h"
#include "recording/recording_reader.h"

namespace vrg {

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
  VRG_RETURN_IF_ERROR(runner->Begin(model, *state));

  ReplayReport r;
  r.recorded_git_hash = h.git_hash;
  r.same_build =
      h.git_hash == GetBuildInfo().git_hash && h.git_hash.find("dirty") == std::string::npos;
  std::array<HandInput, 2> hands{};
  double sum_frame_max = 0;
  auto advance_to = [&](int64_t substep) -> Status {
    if (substep < state->substeps()) {
      return Status::DataLoss(path + ": a record asks for substep " + std::to_string(substep) +
                              " after substep " + std::to_string(state->substeps()));
    }
    while (state->substeps() < substep) {
      VRG_RETURN_IF_ERROR(runner->Substep(model, hands, state.get()));
      state->ClearEvents();
    }
    return Status::Ok();
  };
  VRG_RETURN_IF_ERROR(reader->ForEach([&](const InputRecord* in, const FrameRecord* f) -> Status {
    if (in) {
      VRG_RETURN_IF_ERROR(advance_to(in->substep));
      hands = in->hands;
      ++r.inputs;
      return Status::Ok();
    }
    VRG_RETURN_IF_ERROR(advance_to(f->substep));
    double frame_max = 0;
    bool identical = true;
    const std::vector<Vec3d>& x = state->positions();
    for (size_t i = 0; i < x.size(); ++i) {
      const Vec3f sim = ToFloat(x[i]);
      const Vec3f& rec = f->positions[i];
      identical &= sim.x == rec.x && sim.y == rec.y && sim.z == rec.z;
      frame_max = std::max(frame_max, Norm(ToDouble(sim) - ToDouble(rec)));
    }
    if (!identical && r.first_divergent_frame < 0) r.first_divergent_frame = r.frames;
    r.bit_identical &= identical;
    r.max_divergence_m = std::max(r.max_divergence_m, frame_max);
    sum_frame_max += frame_max;
    ++r.frames;
    if (progress) progress->Advance();
    return Status::Ok();
  }));
  r.substeps = state->substeps();
  r.mean_divergence_m = r.frames > 0 ? sum_frame_max / static_cast<double>(r.frames) : 0;
  return r;
}

}  // namespace vrg
