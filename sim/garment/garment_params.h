// Per-category shape parameters of the procedural garments: their names, ranges, units and how
// they are drawn from a seed. Ranges are part of the canonical-box contract (canonical_box.h): a
// garment made from any in-range parameters lies inside its category's box.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/model/garment_types.h"

namespace vrg {

struct ParamSpec {
  std::string name;
  double min = 0;
  double max = 0;
  std::string unit;  // "m", "deg", "ratio" or "flag" (0 or 1)
  std::string doc;
};

// The parameters of `category`, in the fixed order in which they are drawn.
const std::vector<ParamSpec>& ParamSpecs(Category category);

// A category's parameters [{name, min, max, unit, doc}], canonical box {min, max} and expected
// boundary loops (`vrgarment garment params --json`).
nlohmann::json CategoryParamsJson(Category category);

using GarmentParams = std::map<std::string, double>;

// Draws every parameter of `category` from `seed` (one uniform per parameter, in ParamSpecs order,
// so overriding one parameter leaves the others unchanged), then applies `overrides`. Unknown
// names and out-of-range values are InvalidArgument errors naming the parameter.
// Tshirt: `long_sleeve` is drawn with p = 0.5 and selects the sleeve_length and cuff_ratio
// sub-ranges (short 0.14-0.26 m / 0.72-0.92, long 0.50-0.64 m / 0.45-0.62).
StatusOr<GarmentParams> SampleParams(Category category, uint64_t seed,
                                     const GarmentParams& overrides = {});

// Parses "name=value" (as given to `--set`).
Status ParseParamAssignment(const std::string& text, GarmentParams* overrides);

}  // namespace vrg
