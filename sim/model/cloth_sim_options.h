// ClothSimOptions: every parameter of the cloth simulation, hands and grasping, with units.
// DefaultClothSimOptions(category) gives the tuned per-category values (mass; the rest is shared).
// Values for Bullet 3.24's classic soft-body world (btSoftRigidDynamicsWorld), tuned as
// docs/SIMULATION.md says.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/model/garment_types.h"

namespace vrg {

struct ClothSimOptions {
  // ---- time stepping
  double substep_s = 1.0 / 240;  // fixed substep (s); (0, 1/60]
  int position_iterations = 10;  // Bullet piterations per substep; [1, 100]
  // Links are solved 8 at a time in node-disjoint batches (sim/cloth/link_batches.h) instead of one
  // by one in Bullet's random order by its PSolve_Links; false is stock Bullet (the benchmark's
  // baseline, and what recordings made before the option existed ran).
  bool batched_links = true;
  // The cloth-table contacts are made and solved by our solver (sim/cloth/bullet_cloth.cc) from
  // Bullet's own sampled distance field, bit for bit as Bullet's collision pipeline makes them, but
  // without the tree of node boxes that it refits every substep; false is that pipeline (stock
  // Bullet, and what recordings made before the option existed ran).
  bool own_table_contacts = true;
  // With own_table_contacts: the table box's exact signed distance instead of the sampled field.
  // Off by default: Skirt folds then end with more overstretched links, for a reason not yet found
  // (docs/SIMULATION.md).
  bool exact_table_contacts = false;

  // ---- garment material
  double total_mass_kg = 0.25;        // whole garment, distributed by triangle area; (0, 5]
  double stretch_stiffness = 0.95;    // structural link kLST; (0, 1]
  double bend_stiffness = 0.2;        // bending links (graph distance 2) kLST; [0, 1]
  double damping = 0.01;              // kDP, velocity damping per substep; [0, 1)
  double friction = 0.6;              // kDF, cloth dynamic friction (times the rigid's); [0, 5]
  double drag = 0.01;                 // kDG aerodynamic drag; [0, 1]
  double lift = 0.05;                 // kLF aerodynamic lift; [0, 1]
  double collision_margin_m = 0.006;  // soft-body collision margin against the table; (0, 0.05]

  // ---- scene (world frame: metres, y-up)
  double gravity_mps2 = 9.81;      // magnitude, along -y; [0, 20]
  double table_top_m = 0.569;      // table top height (VR-Garment's); [0, 2]
  double table_size_x_m = 2.2;     // table extent along x (a flat long-sleeved Tshirt is 1.9 m)
  double table_size_z_m = 1.4;     // table extent along z; both (0, 10]
  double table_thickness_m = 0.1;  // a thick box, not a plane (less tunnelling); (0, 1]
  double table_friction = 0.8;     // rigid friction of the table; [0, 5]

  // ---- self-collision (our pass after every substep; Bullet 3.24 has none for one cloth)
  bool self_collision = true;
  double self_collision_thickness_m = 0.008;  // layers are kept this far apart; (0, 0.05]
  // Vertex-triangle pairs closer than thickness * this in the rest pose are neighbours and never
  // collide (1-rings, across seams, the layer gap next to seams); [0, 4].
  double self_collision_rest_exclusion = 1.0;
  double self_collision_friction = 0.3;  // fraction of tangential relative velocity removed; [0, 1]
  // Candidate pairs are listed within thickness + skin and the list is reused until a vertex has
  // moved half the skin (m); 0 rebuilds it every pass. [0, 0.02]
  double self_collision_skin_m = 0.008;
  // Continuous collisions after the proximity pass (sim/cloth/continuous_collision.h): every
  // vertex-triangle and edge-edge pair that meets along the substep's motion is pushed apart, with
  // rigid impact zones as the fail-safe, so that no layer passes through another. Off by default
  // for now: it costs ~2 ms a substep and changes the scripted volunteer's folds
  // (docs/SIMULATION.md); false is the proximity pass alone.
  bool self_collision_ccd = false;
  double self_collision_ccd_separation_m = 0.001;  // a corrected pair ends this far apart; (0, 0.01]

  // ---- strain limiting (after Bullet, before self-collision); 0 disables
  double strain_limit = 1.1;    // links are kept at most this times their rest length; 0 or > 1
  int strain_limit_sweeps = 2;  // Gauss-Seidel sweeps over the links per substep; [1, 10]

  // ---- stability guards
  double max_speed_mps = 8.0;  // node speeds are clamped to this (counted as a warning); > 0

  // ---- hands (world frame)
  double fingertip_radius_m = 0.009;  // collider sphere at each fingertip joint; (0, 0.05]
  double palm_radius_m = 0.03;        // collider sphere at the palm joint; (0, 0.1]
  // ---- grasping by fingertip contact
  double pinch_close_m = 0.025;      // thumb-index tip distance below which a hand pinches; > 0
  double pinch_open_m = 0.040;       // ... above which it releases (hysteresis); > pinch_close_m
  double contact_distance_m = 0.02;  // a fingertip touches the cloth within this of its surface
  double grasp_radius_m = 0.03;      // nodes this close to the pinch point join the grasp patch
  int max_grasp_nodes = 8;           // VR-Garment pins at most 8 ids; [1, 8]
  double grasp_window_s = 0.25;      // a pinch keeps trying to grasp this long after closing
  double overstretch_ratio = 1.2;    // two-hand patch distance limit over its rest distance; > 1
  // A pinch holds its patch like a hinge: the patch turns about the thumb-index axis with the cloth
  // around it, instead of keeping its orientation in the hand (false: rigid, as before).
  bool grasp_hinge = true;

  Status Check() const;
};

// Tuned defaults per category (masses: Tshirt 0.25 kg, Top 0.15, Skirt 0.2, Trousers 0.4).
ClothSimOptions DefaultClothSimOptions(Category category);

// The floating-point fields by name (the names used in recording headers and by --set); the
// integer and boolean fields are position_iterations, max_grasp_nodes, strain_limit_sweeps,
// self_collision, self_collision_ccd, batched_links, own_table_contacts, exact_table_contacts and
// grasp_hinge.
struct ClothSimDoubleField {
  const char* name;
  double ClothSimOptions::*member;
};
const std::vector<ClothSimDoubleField>& ClothSimDoubleFields();

// Applies "NAME=VALUE" (any field above; the booleans take true/false or 1/0) and checks the
// result; on error `options` is unchanged and the message names the field.
Status SetClothSimOption(const std::string& assignment, ClothSimOptions* options);

}  // namespace vrg
