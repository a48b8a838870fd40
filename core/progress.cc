#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace vrg {
namespace {

std::string FormatSeconds(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%.1fs", s);
  } else {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  }
  return buf;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string title, int64_t total, std::string what)
    : ProgressReporter(std::move(title), total, std::move(what), Options()) {}

ProgressReporter::ProgressReporter(std::string title, int64_t total, std::string what,
                                   const Options& options)
    : title_(std::move(title)),
      what_(std::move(what)),
      total_(total == kUnknownTotal ? kUnknownTotal : std::max<int64_t>(total, 0)),
      mode_(options.mode),
      out_(options.out ? options.out : &std::cerr),
      clock_(options.clock ? options.clock : &default_clock_),
      min_line_interval_ns_(options.min_line_interval_ns),
      bar_width_(std::max(options.bar_width, 1)) {
  if (mode_ == Mode::kAuto) mode_ = isatty(STDERR_FILENO) ? Mode::kBar : Mode::kLines;
  start_ns_ = clock_->NowNs();
}

ProgressReporter::~ProgressReporter() { Finish(); }

void ProgressReporter::SetTotal(int64_t total) {
  total_ = std::max<int64_t>(total, 0);
  done_ = std::min(done_, total_);
}

void ProgressReporter::Advance(int64_t n) {
  if (finished_) return;
  done_ = std::min(done_ + n, total_ > 0 ? total_ : done_ + n);
  const int64_t now_ns = clock_->NowNs();
  if (mode_ == Mode::kBar) {
    Print(false);
  } else if (mode_ == Mode::kLines && (done_ < total_ || total_ == kUnknownTotal) &&
             (last_print_ns_ < 0 || now_ns - last_print_ns_ >= min_line_interval_ns_)) {
    Print(false);
    last_print_ns_ = now_ns;
  }
}

void ProgressReporter::Finish() {
  if (finished_) return;
  finished_ = true;
  if (mode_ != Mode::kQuiet) Print(true);
}

void ProgressReporter::Print(bool final_line) {
  if (mode_ == Mode::kQuiet) return;
  const double elapsed_s = NsToSeconds(clock_->NowNs() - start_ns_);
  if (total_ == kUnknownTotal) {
    *out_ << (mode_ == Mode::kBar ? "\r" : "") << title_ << ": " << done_ << " " << what_ << " ("
          << FormatSeconds(elapsed_s) << (final_line ? ", done" : "") << ")"
          << (mode_ == Mode::kBar ? (final_line ? "\x1b[K\n" : "\x1b[K") : "\n");
    out_->flush();
    return;
  }
  const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1.0;
  char pct[16];
  std::snprintf(pct, sizeof(pct), "%3d%%", static_cast<int>(fraction * 100 + 1e-9));
  std::string eta;
  if (!final_line && done_ > 0 && done_ < total_) {
    eta = ", eta " + FormatSeconds(elapsed_s / fraction - elapsed_s);
  }
  const std::string counts = std::to_string(done_) + "/" + std::to_string(total_) + " " + what_;
  if (mode_ == Mode::kBar) {
    const int filled = static_cast<int>(fraction * bar_width_);
    std::string bar(static_cast<size_t>(filled), '=');
    if (filled < bar_width_) bar += '>';
    bar.resize(static_cast<size_t>(bar_width_), ' ');
    *out_ << "\r" << title_ << " [" << bar << "] " << pct << " " << counts << " ("
          << FormatSeconds(elapsed_s) << eta << ")\x1b[K";
    if (final_line) *out_ << "\n";
  } else {
    *out_ << title_ << ": " << counts << " " << pct << " (" << FormatSeconds(elapsed_s) << eta
          << (final_line ? (done_ >= total_ ? ", done" : ", stopped") : "") << ")\n";
  }
  out_->flush();
}

}  // namespace vrg
