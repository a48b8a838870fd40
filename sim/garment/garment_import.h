// Import of user garment meshes (OBJ, e.g. CLOTH3D garments, and glTF/GLB) into GarmentAssets with
// NOCS in a category canonical box. Meshes that the simulator cannot use are rejected with an error
// naming the file and the offending face, edge or vertex.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/model/garment_asset.h"

namespace vrg {

enum class UpAxis { kZ, kY };

struct ImportOptions {
  Category category = Category::kTshirt;
  // Box the NOCS is normalised by (canonical frame, metres); empty = the category's built-in
  // CanonicalBox. Every vertex must lie inside it.
  std::optional<Box3d> canonical_box;
  // Up axis of the file: kZ = already in the canonical frame; kY = y-up with the garment facing +z
  // (CLOTH3D/SMPL, glTF convention), converted by (x, y, z) -> (x, -z, y).
  UpAxis up = UpAxis::kZ;
  int max_vertices = 20000;    // more is an error (the simulator's budget); [3, 1000000]
  double min_angle_deg = 1.0;  // a triangle with a smaller angle is degenerate; [0, 30]
  // Merge vertices with bit-identical positions (glTF exporters split vertices at UV seams).
  bool weld_duplicates = true;

  Status Check() const;
};

// `warnings` (optional) receives notes about repairs (welded or removed vertices).
StatusOr<GarmentAsset> ImportGarmentMesh(const std::string& path, const ImportOptions& options,
                                         std::vector<std::string>* warnings = nullptr);

}  // namespace vrg
