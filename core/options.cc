#include "core/options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace vrg {

std::string FormatNumber(double value) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", value);
  return buf;
}

Status CheckOptionRange(const std::string& field, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return Status::Ok();
  return Status::InvalidArgument(field + ": must be in [" + FormatNumber(lo) + ", " +
                                 FormatNumber(hi) + "], got " + FormatNumber(value));
}

Status CheckOption(bool condition, const std::string& field, const std::string& what) {
  if (condition) return Status::Ok();
  return Status::InvalidArgument(field + ": " + what);
}

Status SplitAssignment(const std::string& assignment, const std::string& what, std::string* name,
                       std::string* value) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size()) {
    return Status::InvalidArgument(what + " '" + assignment + "': expected NAME=VALUE");
  }
  *name = assignment.substr(0, eq);
  *value = assignment.substr(eq + 1);
  return Status::Ok();
}

StatusOr<double> ParseOptionNumber(const std::string& text, const std::string& what,
                                   const std::string& name) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || errno != 0 || *end != '\0' || !std::isfinite(v)) {
    return Status::InvalidArgument(what + " " + name + ": '" + text + "' is not a number");
  }
  return v;
}

}  // namespace vrg
