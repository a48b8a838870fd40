#include "sim/garment/garment_params.h"

#include <cmath>
#include <cstdlib>

#include "core/options.h"
#include "core/random.h"
#include "sim/garment/canonical_box.h"

namespace vrg {
namespace {

const std::vector<ParamSpec> kTshirt = {
    {"long_sleeve", 0, 1, "flag", "1 = long sleeves; selects the sleeve_length/cuff_ratio ranges"},
    {"half_width", 0.22, 0.30, "m", "half the chest width"},
    {"hem_ratio", 0.94, 1.06, "ratio", "hem half width over half_width"},
    {"length", 0.60, 0.78, "m", "hem to neck point (body length)"},
    {"shoulder_drop", 0.03, 0.06, "m", "how far the shoulder point sits below the neck point"},
    {"neck_half_width", 0.075, 0.105, "m", "half the neck opening width"},
    {"neck_depth", 0.05, 0.10, "m", "depth of the neckline below the neck points"},
    {"armhole_depth", 0.18, 0.25, "m", "height of the sleeve where it joins the body"},
    {"sleeve_length", 0.14, 0.64, "m",
     "sleeve length along its axis (short 0.14-0.26, long 0.50-0.64)"},
    {"cuff_ratio", 0.45, 0.92, "ratio",
     "cuff height over armhole_depth (short 0.72-0.92, long 0.45-0.62)"},
    {"sleeve_angle", 0, 15, "deg", "sleeve droop below horizontal in the T-pose"},
    {"body_depth", 0.60, 0.85, "ratio",
     "the wearer's depth over the diameter of a round body of the garment's girth (worn shape)"},
};

const std::vector<ParamSpec> kTrousers = {
    {"waist_half_width", 0.17, 0.23, "m", "half the waist width"},
    {"hip_ratio", 1.02, 1.12, "ratio", "hip half width over waist_half_width"},
    {"length", 0.90, 1.08, "m", "waist to hem"},
    {"rise", 0.24, 0.32, "m", "waist to crotch"},
    {"hem_ratio", 0.60, 0.85, "ratio", "leg opening width over the hip half width"},
    {"leg_spread", 2, 8, "deg", "angle of each leg from vertical in the T-pose"},
    {"body_depth", 0.60, 0.85, "ratio",
     "the wearer's depth over the diameter of a round body of the garment's girth (worn shape)"},
};

const std::vector<ParamSpec> kTop = {
    {"half_width", 0.21, 0.28, "m", "half the chest width"},
    {"hem_ratio", 0.95, 1.08, "ratio", "hem half width over half_width"},
    {"length", 0.50, 0.70, "m", "hem to neck point"},
    {"neck_half_width", 0.07, 0.10, "m", "half the neck opening width"},
    {"neck_depth", 0.08, 0.16, "m", "depth of the neckline below the neck points"},
    {"strap_width", 0.04, 0.07, "m", "shoulder seam length between neck and armhole"},
    {"armhole_depth", 0.17, 0.24, "m", "shoulder point to armpit height"},
    {"body_depth", 0.60, 0.85, "ratio",
     "the wearer's depth over the diameter of a round body of the garment's girth (worn shape)"},
};

const std::vector<ParamSpec> kSkirt = {
    {"waist_half_width", 0.15, 0.22, "m", "half the waist width (straight-line, corner to corner)"},
    {"length", 0.35, 0.75, "m", "waist to hem along the side seam"},
    {"flare", 4, 22, "deg", "angle of each side seam from vertical"},
    {"body_depth", 0.60, 0.85, "ratio",
     "the wearer's depth over the diameter of a round body of the garment's girth (worn shape)"},
};

const ParamSpec* FindSpec(const std::vector<ParamSpec>& specs, const std::string& name) {
  for (const ParamSpec& s : specs) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string KnownNames(const std::vector<ParamSpec>& specs) {
  std::string out;
  for (const ParamSpec& s : specs) out += (out.empty() ? "" : ", ") + s.name;
  return out;
}

}  // namespace

const std::vector<ParamSpec>& ParamSpecs(Category category) {
  switch (category) {
    case Category::kTshirt:
      return kTshirt;
    case Category::kTrousers:
      return kTrousers;
    case Category::kTop:
      return kTop;
    case Category::kSkirt:
      return kSkirt;
  }
  return kTshirt;
}

StatusOr<GarmentParams> SampleParams(Category category, uint64_t seed,
                                     const GarmentParams& overrides) {
  const std::vector<ParamSpec>& specs = ParamSpecs(category);
  for (const auto& [name, value] : overrides) {
    const ParamSpec* spec = FindSpec(specs, name);
    if (!spec) {
      return Status::InvalidArgument(std::string("unknown ") + CategoryName(category) +
                                     " parameter '" + name + "' (known: " + KnownNames(specs) +
                                     ")");
    }
    VRG_RETURN_IF_ERROR(
        CheckOptionRange(std::string(CategoryName(category)) + " parameter '" + name + "'", value,
                         spec->min, spec->max));
    if (spec->unit == "flag" && value != 0 && value != 1) {
      return Status::InvalidArgument("parameter '" + name + "': must be 0 or 1");
    }
  }

  // Stream per category so that categories made from the same seed are unrelated.
  Rng rng = Rng(seed).Fork(static_cast<uint64_t>(category) + 1);
  std::vector<double> u(specs.size());
  for (double& x : u) x = rng.Uniform();

  GarmentParams params;
  for (size_t i = 0; i < specs.size(); ++i) {
    const ParamSpec& s = specs[i];
    params[s.name] = s.unit == "flag" ? (u[i] < 0.5 ? 1.0 : 0.0) : s.min + (s.max - s.min) * u[i];
  }
  if (category == Category::kTshirt) {
    // Sleeve type first (given, implied by a given sleeve_length, or drawn), then its sub-ranges.
    double long_sleeve = params["long_sleeve"];
    if (overrides.count("long_sleeve")) {
      long_sleeve = overrides.at("long_sleeve");
    } else if (overrides.count("sleeve_length")) {
      long_sleeve = overrides.at("sleeve_length") >= 0.40 ? 1.0 : 0.0;
    }
    params["long_sleeve"] = long_sleeve;
    const size_t i_len = 8, i_cuff = 9;  // indices in kTshirt
    params["sleeve_length"] = long_sleeve ? 0.50 + 0.14 * u[i_len] : 0.14 + 0.12 * u[i_len];
    params["cuff_ratio"] = long_sleeve ? 0.45 + 0.17 * u[i_cuff] : 0.72 + 0.20 * u[i_cuff];
  }
  for (const auto& [name, value] : overrides) params[name] = value;
  return params;
}

Status ParseParamAssignment(const std::string& text, GarmentParams* overrides) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return Status::InvalidArgument("--set '" + text + "': expected NAME=VALUE");
  }
  const std::string name = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  char* end = nullptr;
  const double value = std::strtod(value_text.c_str(), &end);
  if (end == value_text.c_str() || *end != '\0' || !std::isfinite(value)) {
    return Status::InvalidArgument("--set '" + text + "': '" + value_text + "' is not a number");
  }
  (*overrides)[name] = value;
  return Status::Ok();
}

nlohmann::json CategoryParamsJson(Category c) {
  const Box3d box = CanonicalBox(c);
  nlohmann::json params = nlohmann::json::array();
  for (const ParamSpec& p : ParamSpecs(c)) {
    params.push_back(
        {{"name", p.name}, {"min", p.min}, {"max", p.max}, {"unit", p.unit}, {"doc", p.doc}});
  }
  return {
      {"params", params},
      {"canonical_box",
       {{"min", {box.min.x, box.min.y, box.min.z}}, {"max", {box.max.x, box.max.y, box.max.z}}}},
      {"boundary_loops", ExpectedBoundaryLoops(c)}};
}

}  // namespace vrg
