// `vrgarment validate`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "validation/report.h"
#include "validation/tracking_eval.h"

namespace vrg {
namespace {

struct ValidateArgs {
  std::string dataset, split = "test", splits, init = "gt", tracker = "knn", report, plot,
                       predictions_out, model_cmd;
  bool json = false;
  bool allow_empty = false;
};

int RunValidate(const ValidateArgs& a) {
  ValidateOptions o;
  o.split = a.split;
  o.splits_json = a.splits;
  o.tracker = a.tracker;
  o.predictions_out = a.predictions_out;
  o.model_cmd = a.model_cmd;
  o.init = a.init == "noise1"   ? InitMode::kNoise1
           : a.init == "noise2" ? InitMode::kNoise2
           : a.init == "noise3" ? InitMode::kNoise3
                                : InitMode::kGt;
  StatusOr<ValidationReport> r = [&] {
    ProgressReporter progress(
        "validate " + a.tracker, ProgressReporter::kUnknownTotal, "videos",
        {a.json ? ProgressReporter::Mode::kQuiet : ProgressReporter::Mode::kAuto});
    return Validate(a.dataset, o, &progress);
  }();
  if (!r.ok()) return ReportError(r.status().message());
  int64_t frames = 0;
  for (const auto& [c, m] : r->categories) frames += m.frames;
  if (frames == 0 && !a.allow_empty) {
    return ReportError("no frames evaluated: the '" + a.split + "' split of " + a.dataset +
                       " has no frames inside grasp intervals (try --split all, or "
                       "--allow-empty to write the empty table)");
  }
  const std::string md = ValidationReportMarkdown(*r, o);
  if (!a.report.empty()) {
    const Status s = WriteFileAtomic(a.report, md);
    if (!s.ok()) return ReportError(s.message());
  }
  if (!a.plot.empty()) {
    const Status s = WriteDCorrPlot(a.plot, *r, o, a.init);
    if (!s.ok()) return ReportError(s.message());
  }
  if (a.json) {
    nlohmann::json j = ValidationReportJson(*r, o);
    j["init"] = a.init;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << md;
  }
  return 0;
}

}  // namespace

void AddValidateCommands(CLI::App* app, int* exit_code) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* v = app->add_subcommand(
      "validate",
      "Run a tracker on a VR-Folding dataset and score it with GarmentTracking's metrics (A_d, "
      "D_corr, D_chamf, D_nocs), per category");
  v->add_option("dataset", a->dataset, "VR-Folding dataset (zarr)")
      ->required()
      ->check(CLI::ExistingDirectory);
  v->add_option("--split", a->split, "train, val, test or all")
      ->capture_default_str()
      ->check(CLI::IsMember({"train", "val", "test", "all"}));
  v->add_option("--splits", a->splits,
                "A splits.json from `vrgarment split` (default: GarmentTracking's 8,1,1 seed 0)")
      ->check(CLI::ExistingFile);
  v->add_option("--init", a->init,
                "First-frame initialisation: gt, or noise1/2/3 (1x/2x/3x the paper's perturbation)")
      ->capture_default_str()
      ->check(CLI::IsMember({"gt", "noise1", "noise2", "noise3"}));
  v->add_option(
       "--tracker", a->tracker,
       "knn (NOCS nearest-neighbour baseline), mesh (canonical mesh deformed as-rigid-as-possible "
       "to the points; level with knn on folding, worse on flings) or oracle (GT: checks the data)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mesh", "knn", "oracle"}));
  v->add_option("--report", a->report, "Also write the tables as Markdown");
  v->add_option(
      "--predictions-out", a->predictions_out,
      "Also write the predictions in GarmentTracking's layout: DIR/<Category>/prediction.zarr "
      "+ config.yaml (their eval_tracking.py reads them)");
  v->add_option("--model-cmd", a->model_cmd,
                "Score an external model instead: the command runs with VRG_DATASET, VRG_SPLIT and "
                "VRG_PREDICTION_DIR set and writes $VRG_PREDICTION_DIR/<Category>/prediction.zarr");
  v->add_option(
      "--plot", a->plot,
      "PNG of D_corr over time: a panel per category, a line per video, the A_d thresholds dotted");
  v->add_flag(
      "--json", a->json,
      "Per category: A3cm, A5cm, A8cm, A10cm, A15cm, D_corr_cm, D_chamf_cm, D_nocs, frames, fps");
  v->add_flag("--allow-empty", a->allow_empty,
              "Exit 0 and write the (all-NaN) tables even when the split has no frames");
  v->callback([a, exit_code] { *exit_code = RunValidate(*a); });
}

}  // namespace vrg
