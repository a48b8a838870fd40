// Garment vocabulary shared by the generator, importer, file formats and later stages: the
// VR-Folding categories and the per-vertex labels (panel and region).
//
// Canonical (rest) frame, metres, right-handed, z-up (like CLOTH3D's canonical meshes and the
// VR-Folding NOCS space): +x = the wearer's left, +y = towards the wearer's back, +z = up.
// The garment lies in its flat T-pose: front panel at y <= 0, back panel at y >= 0, hem (or leg
// openings) at the bottom, neck (or waist) at the top. docs/GARMENTS.md has the full description.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vrg {

// VR-Folding category names; the numeric values are stable (used in files).
enum class Category : uint8_t { kTshirt = 0, kTrousers = 1, kTop = 2, kSkirt = 3 };
constexpr int kNumCategories = 4;

const char* CategoryName(Category category);  // "Tshirt", "Trousers", "Top", "Skirt"
// Exact, case-sensitive match of the VR-Folding name.
std::optional<Category> ParseCategory(std::string_view name);
std::vector<Category> AllCategories();

// Which side of the garment a vertex belongs to. Seam vertices are shared by front and back.
enum class Panel : uint8_t { kFront = 0, kBack = 1, kSeam = 2, kUnknown = 3 };
constexpr int kNumPanels = 4;
const char* PanelName(Panel panel);  // "front", "back", "seam", "unknown"

// Body part a vertex covers; "left"/"right" are the wearer's (left = +x).
enum class Region : uint8_t {
  kTorso = 0,        // Tshirt/Top body, the whole Skirt
  kLeftSleeve = 1,   // Tshirt, beyond the left armhole line
  kRightSleeve = 2,  // Tshirt
  kPelvis = 3,       // Trousers above the crotch
  kLeftLeg = 4,      // Trousers below the crotch, x > 0
  kRightLeg = 5,     // Trousers below the crotch, x < 0
  kUnknown = 6,      // imported meshes
};
constexpr int kNumRegions = 7;
const char* RegionName(Region region);  // "torso", "left_sleeve", ..., "unknown"

// The shape a garment's NOCS is computed from: the worn, three-dimensional shape (VR-Folding's
// definition), or the flat pattern (garments, recordings and datasets made before worn shapes).
enum class NocsShape : uint8_t { kFlat = 0, kWorn = 1 };
const char* NocsShapeName(NocsShape shape);  // "flat", "worn"
std::optional<NocsShape> ParseNocsShape(std::string_view name);

// The number of openings (boundary loops) a garment of this category has:
// Tshirt 4 (neck, hem, 2 cuffs), Top 4 (neck, hem, 2 armholes), Trousers 3 (waist, 2 leg
// openings), Skirt 2 (waist, hem).
int ExpectedBoundaryLoops(Category category);

}  // namespace vrg
