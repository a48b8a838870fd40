// The validation report: JSON, Markdown (per category, and per task and category when the
// dataset mixes tasks), and a plot of D_corr over time.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "validation/tracking_eval.h"

namespace vrg {

nlohmann::json ValidationReportJson(const ValidationReport& r, const ValidateOptions& o);
std::string ValidationReportMarkdown(const ValidationReport& r, const ValidateOptions& o);
// D_corr over time (PNG): a title naming the tracker, split and `init`; one panel per category
// with its mean, axes in cm and evaluated frames with ticks, the A_d thresholds dashed and
// labelled, one line per video and a legend of the videos.
Status WriteDCorrPlot(const std::string& path, const ValidationReport& r, const ValidateOptions& o,
                      const std::string& init);

}  // namespace vrg
