#include "sim/model/cloth_sim_options.h"

#include <cmath>
#include <utility>

#include "core/options.h"

namespace vrg {
namespace {

const std::vector<ClothSimDoubleField> kDoubleFields = {
    {"substep_s", &ClothSimOptions::substep_s},
    {"total_mass_kg", &ClothSimOptions::total_mass_kg},
    {"stretch_stiffness", &ClothSimOptions::stretch_stiffness},
    {"bend_stiffness", &ClothSimOptions::bend_stiffness},
    {"damping", &ClothSimOptions::damping},
    {"friction", &ClothSimOptions::friction},
    {"drag", &ClothSimOptions::drag},
    {"lift", &ClothSimOptions::lift},
    {"collision_margin_m", &ClothSimOptions::collision_margin_m},
    {"gravity_mps2", &ClothSimOptions::gravity_mps2},
    {"table_top_m", &ClothSimOptions::table_top_m},
    {"table_size_x_m", &ClothSimOptions::table_size_x_m},
    {"table_size_z_m", &ClothSimOptions::table_size_z_m},
    {"table_thickness_m", &ClothSimOptions::table_thickness_m},
    {"table_friction", &ClothSimOptions::table_friction},
    {"self_collision_thickness_m", &ClothSimOptions::self_collision_thickness_m},
    {"self_collision_rest_exclusion", &ClothSimOptions::self_collision_rest_exclusion},
    {"self_collision_friction", &ClothSimOptions::self_collision_friction},
    {"self_collision_skin_m", &ClothSimOptions::self_collision_skin_m},
    {"self_collision_ccd_separation_m", &ClothSimOptions::self_collision_ccd_separation_m},
    {"strain_limit", &ClothSimOptions::strain_limit},
    {"max_speed_mps", &ClothSimOptions::max_speed_mps},
    {"fingertip_radius_m", &ClothSimOptions::fingertip_radius_m},
    {"palm_radius_m", &ClothSimOptions::palm_radius_m},
    {"pinch_close_m", &ClothSimOptions::pinch_close_m},
    {"pinch_open_m", &ClothSimOptions::pinch_open_m},
    {"contact_distance_m", &ClothSimOptions::contact_distance_m},
    {"grasp_radius_m", &ClothSimOptions::grasp_radius_m},
    {"grasp_window_s", &ClothSimOptions::grasp_window_s},
    {"overstretch_ratio", &ClothSimOptions::overstretch_ratio},
};

const std::pair<const char*, bool ClothSimOptions::*> kBoolFields[] = {
    {"self_collision", &ClothSimOptions::self_collision},
    {"self_collision_ccd", &ClothSimOptions::self_collision_ccd},
    {"batched_links", &ClothSimOptions::batched_links},
    {"own_table_contacts", &ClothSimOptions::own_table_contacts},
    {"exact_table_contacts", &ClothSimOptions::exact_table_contacts},
    {"grasp_hinge", &ClothSimOptions::grasp_hinge},
};

}  // namespace

const std::vector<ClothSimDoubleField>& ClothSimDoubleFields() { return kDoubleFields; }

Status SetClothSimOption(const std::string& assignment, ClothSimOptions* options) {
  std::string name, text;
  VRG_RETURN_IF_ERROR(SplitAssignment(assignment, "sim option", &name, &text));
  bool ClothSimOptions::*flag = nullptr;
  for (const auto& [flag_name, member] : kBoolFields) {
    if (name == flag_name) flag = member;
  }
  if (flag != nullptr && (text == "true" || text == "false")) {
    ClothSimOptions o = *options;
    o.*flag = text == "true";
    VRG_RETURN_IF_ERROR(o.Check());  // exact_table_contacts needs own_table_contacts
    *options = o;
    return Status::Ok();
  }
  VRG_ASSIGN_OR_RETURN(const double value, ParseOptionNumber(text, "sim option", name));
  ClothSimOptions o = *options;
  bool found = false;
  for (const ClothSimDoubleField& f : ClothSimDoubleFields()) {
    if (name == f.name) {
      o.*(f.member) = value;
      found = true;
    }
  }
  auto integer = [&](int* field) {
    found = true;
    if (value != std::floor(value)) return false;
    *field = static_cast<int>(value);
    return true;
  };
  if (name == "position_iterations" && !integer(&o.position_iterations)) {
    return Status::InvalidArgument("sim option position_iterations: must be an integer");
  }
  if (name == "max_grasp_nodes" && !integer(&o.max_grasp_nodes)) {
    return Status::InvalidArgument("sim option max_grasp_nodes: must be an integer");
  }
  if (name == "strain_limit_sweeps" && !integer(&o.strain_limit_sweeps)) {
    return Status::InvalidArgument("sim option strain_limit_sweeps: must be an integer");
  }
  if (flag != nullptr) {
    found = true;
    o.*flag = value != 0;
  }
  if (!found) {
    std::string names;
    for (const ClothSimDoubleField& f : ClothSimDoubleFields()) names += std::string(" ") + f.name;
    return Status::InvalidArgument(
        "unknown sim option '" + name +
        "'; known: position_iterations max_grasp_nodes strain_limit_sweeps self_collision "
        "self_collision_ccd batched_links own_table_contacts exact_table_contacts grasp_hinge" +
        names);
  }
  VRG_RETURN_IF_ERROR(o.Check());
  *options = o;
  return Status::Ok();
}

Status ClothSimOptions::Check() const {
  const std::string p = "ClothSimOptions.";
  VRG_RETURN_IF_ERROR(CheckOption(substep_s > 0 && substep_s <= 1.0 / 60, p + "substep_s",
                                  "must be in (0, 1/60], got " + FormatNumber(substep_s)));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "position_iterations", position_iterations, 1, 100));
  VRG_RETURN_IF_ERROR(CheckOption(total_mass_kg > 0 && total_mass_kg <= 5, p + "total_mass_kg",
                                  "must be in (0, 5], got " + FormatNumber(total_mass_kg)));
  VRG_RETURN_IF_ERROR(CheckOption(stretch_stiffness > 0 && stretch_stiffness <= 1,
                                  p + "stretch_stiffness", "must be in (0, 1]"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "bend_stiffness", bend_stiffness, 0, 1));
  VRG_RETURN_IF_ERROR(CheckOption(damping >= 0 && damping < 1, p + "damping", "must be in [0, 1)"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "friction", friction, 0, 5));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "drag", drag, 0, 1));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "lift", lift, 0, 1));
  VRG_RETURN_IF_ERROR(CheckOption(collision_margin_m > 0 && collision_margin_m <= 0.05,
                                  p + "collision_margin_m", "must be in (0, 0.05]"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "gravity_mps2", gravity_mps2, 0, 20));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "table_top_m", table_top_m, 0, 2));
  VRG_RETURN_IF_ERROR(CheckOption(
      table_size_x_m > 0 && table_size_x_m <= 10 && table_size_z_m > 0 && table_size_z_m <= 10,
      p + "table_size_x_m", "table sizes must be in (0, 10]"));
  VRG_RETURN_IF_ERROR(CheckOption(table_thickness_m > 0 && table_thickness_m <= 1,
                                  p + "table_thickness_m", "must be in (0, 1]"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "table_friction", table_friction, 0, 5));
  VRG_RETURN_IF_ERROR(CheckOption(own_table_contacts || !exact_table_contacts,
                                  p + "exact_table_contacts", "needs own_table_contacts"));
  VRG_RETURN_IF_ERROR(
      CheckOption(self_collision_thickness_m > 0 && self_collision_thickness_m <= 0.05,
                  p + "self_collision_thickness_m", "must be in (0, 0.05]"));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange(p + "self_collision_rest_exclusion", self_collision_rest_exclusion, 0, 4));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange(p + "self_collision_friction", self_collision_friction, 0, 1));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange(p + "self_collision_skin_m", self_collision_skin_m, 0, 0.02));
  VRG_RETURN_IF_ERROR(CheckOption(
      self_collision_ccd_separation_m > 0 && self_collision_ccd_separation_m <= 0.01,
      p + "self_collision_ccd_separation_m", "must be in (0, 0.01]"));
  VRG_RETURN_IF_ERROR(CheckOption(strain_limit == 0 || (strain_limit > 1 && strain_limit <= 10),
                                  p + "strain_limit", "must be 0 (off) or in (1, 10]"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "strain_limit_sweeps", strain_limit_sweeps, 1, 10));
  VRG_RETURN_IF_ERROR(CheckOption(max_speed_mps > 0, p + "max_speed_mps", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(fingertip_radius_m > 0 && fingertip_radius_m <= 0.05,
                                  p + "fingertip_radius_m", "must be in (0, 0.05]"));
  VRG_RETURN_IF_ERROR(CheckOption(palm_radius_m > 0 && palm_radius_m <= 0.1, p + "palm_radius_m",
                                  "must be in (0, 0.1]"));
  VRG_RETURN_IF_ERROR(CheckOption(pinch_close_m > 0, p + "pinch_close_m", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(pinch_open_m > pinch_close_m, p + "pinch_open_m",
                                  "must be greater than pinch_close_m"));
  VRG_RETURN_IF_ERROR(CheckOption(contact_distance_m > 0, p + "contact_distance_m", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(grasp_radius_m > 0, p + "grasp_radius_m", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "max_grasp_nodes", max_grasp_nodes, 1, 8));
  VRG_RETURN_IF_ERROR(CheckOptionRange(p + "grasp_window_s", grasp_window_s, 0, 10));
  VRG_RETURN_IF_ERROR(
      CheckOption(overstretch_ratio > 1, p + "overstretch_ratio", "must be greater than 1"));
  return Status::Ok();
}

ClothSimOptions DefaultClothSimOptions(Category category) {
  ClothSimOptions o;
  switch (category) {
    case Category::kTshirt:
      o.total_mass_kg = 0.25;
      break;
    case Category::kTop:
      o.total_mass_kg = 0.15;
      break;
    case Category::kSkirt:
      o.total_mass_kg = 0.20;
      break;
    case Category::kTrousers:
      o.total_mass_kg = 0.40;
      break;
  }
  return o;
}

}  // namespace vrg
