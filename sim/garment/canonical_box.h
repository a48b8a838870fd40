// The category-level canonical boxes that define each category's NOCS space. They are part of the
// on-disk contract (stored in every garment file and, later, as the dataset's
// summary/cloth_canonical_aabb_union): never recompute them per instance, and change them only
// together with kCanonicalBoxVersion.
#pragma once

#include "core/status.h"
#include "core/vec.h"
#include "sim/model/garment_types.h"

namespace vrg {

// 2: sized to the worn shapes (1 was the flat patterns', +-1 cm in y; garments of format 1 carry
// those in their files).
constexpr int kCanonicalBoxVersion = 2;
// The largest front/back layer gap of the flat pattern the generator accepts (m).
constexpr double kMaxLayerGapM = 0.02;

// The fixed box of `category` (canonical frame, metres): it contains the worn shape of every
// procedural garment made from in-range parameters, with a small margin.
Box3d CanonicalBox(Category category);

// The union of the worn shapes' boxes over the parameter extremes: every parameter at its minimum,
// every one at its maximum, and each one alone at its minimum with the others at their maximum
// and alone at its maximum with the others at their minimum. What CanonicalBox was checked against;
// tests use it to prove that the contract still holds for the current generator.
StatusOr<Box3d> WornRangeBox(Category category, int target_vertices = 2000);

}  // namespace vrg
