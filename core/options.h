// Options conventions (COLMAP's `<Stage>Options` + `Check()`): every stage takes one options struct
// with defaults in the struct, one comment per field with units and special values, and a
// `Status Check() const` that names the first offending field, e.g.
//   GarmentOptions.target_vertices: must be in [300, 20000], got 50
// The helpers below keep those messages uniform.
#pragma once

#include <string>

#include "core/status.h"

namespace vrg {

// InvalidArgument "FIELD: must be in [LO, HI], got VALUE" unless lo <= value <= hi.
Status CheckOptionRange(const std::string& field, double value, double lo, double hi);
// InvalidArgument "FIELD: WHAT" unless `condition`.
Status CheckOption(bool condition, const std::string& field, const std::string& what);

// Formats a double with up to 6 significant digits ("0.012", "2500").
std::string FormatNumber(double value);

// Splits a command-line override "NAME=VALUE" (both non-empty); `what` names the kind in errors
// ("sim option 'x': expected NAME=VALUE").
Status SplitAssignment(const std::string& assignment, const std::string& what, std::string* name,
                       std::string* value);
// The whole of `text` as a finite number, or an error "WHAT NAME: 'TEXT' is not a number".
StatusOr<double> ParseOptionNumber(const std::string& text, const std::string& what,
                                   const std::string& name);

}  // namespace vrg
