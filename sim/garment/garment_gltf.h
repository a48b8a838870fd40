// Garments as glTF 2.0 binary (.glb): loadable by standard viewers (POSITION + indices, one mesh,
// one node), with the VR-Garment data as application-specific vertex attributes and mesh extras:
//   _NOCS    FLOAT VEC3          per-vertex NOCS in [0, 1]^3
//   _LABELS  UNSIGNED_BYTE VEC4  (panel, region, 0, 0), see garment_types.h
//   _TWIN    FLOAT SCALAR        front/back twin vertex index, -1 if unknown
//   _WORN    FLOAT VEC3          the worn shape NOCS is defined on (format 2, nocs_shape "worn")
//   meshes[0].extras.vrgarment   metadata, schema in schemas/garment.schema.json
// Encoding is deterministic: the same asset gives the same bytes.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/vec.h"
#include "sim/model/garment_asset.h"

namespace vrg {

// 2 added the worn shape (`_WORN`, extras.nocs_shape); 3 puts the mesh under a node that stands
// it up in glTF's y-up frame (the vertex data is unchanged). Format 1 files read as flat-NOCS
// garments.
constexpr int kGarmentFormatVersion = 3;

// The .glb bytes of `asset`.
StatusOr<std::string> EncodeGarmentGlb(const GarmentAsset& asset);
// Encodes and writes atomically (a crash never leaves a partial file at `path`).
Status WriteGarmentGlb(const GarmentAsset& asset, const std::string& path);
// Reads a garment written by WriteGarmentGlb (format 1 or 2); errors name the file and field.
StatusOr<GarmentAsset> ReadGarmentGlb(const std::string& path);

// Whether `path` is a glTF file written by WriteGarmentGlb (its first mesh carries VR-Garment's
// extras); an error when it is no readable glTF.
StatusOr<bool> IsGarmentGlb(const std::string& path);

// Any triangle mesh from a .gltf/.glb file (all triangle primitives of the default scene, node
// transforms applied: glTF's y-up frame), for the importer.
struct TriangleSoup {
  std::vector<Vec3f> positions;
  std::vector<std::array<int32_t, 3>> faces;
};
StatusOr<TriangleSoup> LoadGltfTriangles(const std::string& path);

}  // namespace vrg
