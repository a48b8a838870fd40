// The category-level canonical boxes that define each category's NOCS space. They are part of the
// on-disk contract (stored in every garment file and, later, as the dataset's
// summary/cloth_canonical_aabb_union): never recompute them per instance, and change them only
// together with kCanonicalBoxVersion.
#pragma once

#include "core/vec.h"
#include "sim/model/garment_types.h"

namespace vrg {

constexpr int kCanonicalBoxVersion = 1;
// The largest front/back layer gap the generator accepts (m); the boxes' y extent is +-half that.
constexpr double kMaxLayerGapM = 0.02;

// The fixed box of `category` (canonical frame, metres): it contains every procedural garment made
// from in-range parameters, with a small margin.
Box3d CanonicalBox(Category category);

// The union of the outline boxes over all corners of the parameter ranges (2^k combinations),
// with y = +-kMaxLayerGapM/2: what CanonicalBox was derived from. Used by tests to prove the
// contract still holds for the current generator.
Box3d ParamRangeBox(Category category);

}  // namespace vrg
