#include "sim/model/garment_types.h"

namespace vrg {

const char* CategoryName(Category category) {
  switch (category) {
    case Category::kTshirt:
      return "Tshirt";
    case Category::kTrousers:
      return "Trousers";
    case Category::kTop:
      return "Top";
    case Category::kSkirt:
      return "Skirt";
  }
  return "?";
}

std::optional<Category> ParseCategory(std::string_view name) {
  for (Category c : AllCategories()) {
    if (name == CategoryName(c)) return c;
  }
  return std::nullopt;
}

std::vector<Category> AllCategories() {
  return {Category::kTshirt, Category::kTrousers, Category::kTop, Category::kSkirt};
}

const char* NocsShapeName(NocsShape shape) { return shape == NocsShape::kWorn ? "worn" : "flat"; }

std::optional<NocsShape> ParseNocsShape(std::string_view name) {
  if (name == "worn") return NocsShape::kWorn;
  if (name == "flat") return NocsShape::kFlat;
  return std::nullopt;
}

const char* PanelName(Panel panel) {
  switch (panel) {
    case Panel::kFront:
      return "front";
    case Panel::kBack:
      return "back";
    case Panel::kSeam:
      return "seam";
    case Panel::kUnknown:
      return "unknown";
  }
  return "?";
}

const char* RegionName(Region region) {
  switch (region) {
    case Region::kTorso:
      return "torso";
    case Region::kLeftSleeve:
      return "left_sleeve";
    case Region::kRightSleeve:
      return "right_sleeve";
    case Region::kPelvis:
      return "pelvis";
    case Region::kLeftLeg:
      return "left_leg";
    case Region::kRightLeg:
      return "right_leg";
    case Region::kUnknown:
      return "unknown";
  }
  return "?";
}

int ExpectedBoundaryLoops(Category category) {
  switch (category) {
    case Category::kTshirt:
      return 4;
    case Category::kTrousers:
      return 3;
    case Category::kTop:
      return 4;
    case Category::kSkirt:
      return 2;
  }
  return 0;
}

}  // namespace vrg
