#include "sim/cloth_sim_options.h"

#include "core/options.h"

namespace vrg {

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
  VRG_RETURN_IF_ERROR(
      CheckOption(self_collision_thickness_m > 0 && self_collision_thickness_m <= 0.05,
                  p + "self_collision_thickness_m", "must be in (0, 0.05]"));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange(p + "self_collision_rest_exclusion", self_collision_rest_exclusion, 0, 4));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange(p + "self_collision_friction", self_collision_friction, 0, 1));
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
