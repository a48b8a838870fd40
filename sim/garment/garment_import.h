// Import of user garment meshes (OBJ, e.g. CLOTH3D garments, and glTF/GLB) into GarmentAssets with
// NOCS in a category canonical box. Meshes that the simulator cannot use are rejected with an error
// naming the file and the offending face, edge or vertex.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/garment/worn_shape.h"
#include "sim/model/garment_asset.h"

namespace vrg {

enum class UpAxis { kZ, kY };

// What the imported mesh's shape is: kWorn = the garment as worn (CLOTH3D-style), which becomes
// both the rest mesh and the canonical (NOCS) shape; kFlat = a flat two-layer pattern, the rest
// mesh, given a worn shape by the generator's inflation (worn_shape.h).
enum class ImportShape { kWorn, kFlat };

struct ImportOptions {
  Category category = Category::kTshirt;
  // Box the NOCS is normalised by (canonical frame, metres); empty = the category's built-in
  // CanonicalBox. Every vertex of the canonical shape (the mesh, or its worn shape for kFlat) must
  // lie inside it.
  std::optional<Box3d> canonical_box;
  // Up axis of the file: kZ = already in the canonical frame; kY = y-up with the garment facing +z
  // (CLOTH3D/SMPL, glTF convention), converted by (x, y, z) -> (x, -z, y). Unset: kY for glTF
  // files (the format is y-up; node transforms are applied), kZ for OBJ.
  std::optional<UpAxis> up;
  int max_vertices = 20000;    // more is an error (the simulator's budget); [3, 1000000]
  double min_angle_deg = 1.0;  // a triangle with a smaller angle is degenerate; [0, 30]
  ImportShape shape = ImportShape::kWorn;
  // For kFlat: how the worn shape is made (body_half_depth_m 0 = round tubes).
  WornShapeOptions worn;
  // Merge vertices with bit-identical positions (glTF exporters split vertices at UV seams).
  bool weld_duplicates = true;

  Status Check() const;
};

// `warnings` (optional) receives notes about repairs (welded or removed vertices).
StatusOr<GarmentAsset> ImportGarmentMesh(const std::string& path, const ImportOptions& options,
                                         std::vector<std::string>* warnings = nullptr);

// The garment of an episode: a VR-Garment .glb (from `garment make` or `garment import`) as it
// is, with its labels, worn shape and NOCS, when its category is `options.category`; any other
// mesh imported with `options`.
StatusOr<GarmentAsset> LoadEpisodeGarment(const std::string& path, const ImportOptions& options);

}  // namespace vrg
