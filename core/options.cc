#include "core/options.h"

#include <cstdio>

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

}  // namespace vrg
