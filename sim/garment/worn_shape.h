// The worn shape of a garment: its flat two-layer pattern inflated into the three-dimensional
// shape it has on a T-posed body, the shape VR-Folding's NOCS is defined on (CLOTH3D's garments as
// worn). Front and back separate, sleeves and legs become tubes, openings open up.
//
// Method, an inflated membrane made isometric:
//  1. Layers. Each vertex is on the front layer (its faces face -y), the back one (+y), or a fold
//     between them (a seam).
//  2. Inflation. A membrane under pressure: -laplace(h) = 1 over the flat pattern (cotangent
//     Laplacian, Eigen's sparse LDLT), h = 0 on the folds, free at the openings. Across a strip of
//     half width w between two seams, sqrt(2 h) is a half circle of radius w; a round tube of that
//     cloth has radius 2 w / pi. Each layer moves to y = -+ depth_scale * sqrt(2 h), smoothly
//     limited by the body's half depth, so tubes of every width come out round and the torso
//     elliptic.
//  3. Isometry. Gauss-Seidel sweeps (alternately forwards and backwards) project every edge back
//     to its flat length, which pulls the seams in around the tube. Their number grows with the
//     vertex count, so every resolution converges alike (~0.15 s at 2,000 vertices, ~2.5 s at
//     8,000).
// The same input gives bit-identical output. Limits: non-developable parts (shoulders, crotch)
// keep a few per cent of stretch and small wrinkles; there is no body collision, so a garment the
// body would hold open (a wide skirt) hangs as a tube of its own girth.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/status.h"
#include "core/vec.h"

namespace vrg {

// The most vertices MakeWornShape takes: its sweeps grow with the count, so the cost grows with
// its square (~0.15 s at 2,000 vertices, ~15 s at 20,000).
constexpr int64_t kMaxWornShapeVertices = 20000;

struct WornShapeOptions {
  // The initial depth over the inflated half circle's: 2 / pi is a round tube's; [0.05, 2].
  double depth_scale = 2 / M_PI;
  // Edge-projection sweeps that make the inflated shape isometric to the pattern, per 2,000
  // vertices (meshes with more get proportionally more); [0, 100000].
  int sweeps = 2000;
  // How much of an edge's shortening each sweep undoes (stretch is undone fully); [0, 1].
  double compression = 1.0;
  // Half the body's depth (m): the inflation's depth is smoothly limited to it (d / (1 +
  // (d / limit)^4)^(1/4)), which flattens the torso's front and back; 0 = no limit.
  double body_half_depth_m = 0;

  Status Check() const;
};

// `flat`: the pattern's rest positions (the two layers a small gap apart, front at y < 0 facing
// -y); `faces`: consistently oriented, normals outwards. Returns the worn positions, vertex for
// vertex. Errors: more than kMaxWornShapeVertices, or a piece with no seam (naming a vertex).
StatusOr<std::vector<Vec3f>> MakeWornShape(const std::vector<Vec3f>& flat,
                                           const std::vector<std::array<int32_t, 3>>& faces,
                                           const WornShapeOptions& options);

}  // namespace vrg
