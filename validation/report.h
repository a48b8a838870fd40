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
// D_corr over time: one panel per category, one line per video (PNG).
Status WriteDCorrPlot(const std::string& path, const ValidationReport& r);

}  // namespace vrg
