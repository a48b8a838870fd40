#include "sim/garment/garment_generator.h"

#include <cmath>
#include <cstdlib>

#include "core/options.h"
#include "sim/garment/canonical_box.h"
#include "sim/garment/garment_outline.h"
#include "sim/garment/pattern_mesher.h"
#include "sim/garment/worn_shape.h"

namespace vrg {
namespace {

// Quadratic ease-out: 0 at the seam, slope 2 there, 1 with zero slope at t = 1.
double GapProfile(double t) {
  t = std::min(std::max(t, 0.0), 1.0);
  return 1 - (1 - t) * (1 - t);
}

int64_t WeldedVertexCount(const PatternMesh& m) {
  int64_t seam = 0;
  for (bool s : m.on_seam) seam += s;
  return 2 * static_cast<int64_t>(m.vertices.size()) - seam;
}

}  // namespace

double BodyHalfDepth(Category category, const GarmentParams& p) {
  double half_width = 0;
  switch (category) {
    case Category::kTshirt:
    case Category::kTop:
      half_width = p.at("half_width");
      break;
    case Category::kTrousers:
      half_width = p.at("waist_half_width") * p.at("hip_ratio");
      break;
    case Category::kSkirt:
      half_width = p.at("waist_half_width");
      break;
  }
  return p.at("body_depth") * 2 * half_width / M_PI;
}

Status GarmentOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("GarmentOptions.target_vertices", target_vertices, 300, 20000));
  VRG_RETURN_IF_ERROR(CheckOption(
      layer_gap_m > 0 && layer_gap_m <= kMaxLayerGapM, "GarmentOptions.layer_gap_m",
      "must be in (0, " + FormatNumber(kMaxLayerGapM) + "], got " + FormatNumber(layer_gap_m)));
  VRG_RETURN_IF_ERROR(CheckOptionRange("GarmentOptions.gap_ramp_m", gap_ramp_m, 0.005, 0.2));
  VRG_RETURN_IF_ERROR(
      CheckOptionRange("GarmentOptions.smoothing_iterations", smoothing_iterations, 0, 100));
  return worn.Check();
}

namespace {

// The worn shape (filled by a body of the parameters' proportions) and NOCS of it; an error if a
// worn vertex leaves the category's box, which would put NOCS outside [0, 1].
Status AddWornShapeAndNocs(const GarmentOptions& options, const GarmentParams& params,
                           GarmentAsset* g) {
  WornShapeOptions wo = options.worn;
  wo.body_half_depth_m = BodyHalfDepth(options.category, params);
  VRG_ASSIGN_OR_RETURN(g->worn_positions, MakeWornShape(g->rest_positions, g->faces, wo));
  for (size_t i = 0; i < g->worn_positions.size(); ++i) {
    const Vec3d p = ToDouble(g->worn_positions[i]);
    if (!g->canonical_box.Contains(p))
      return Status::Internal(
          std::string(CategoryName(options.category)) + " seed " + std::to_string(options.seed) +
          ": worn vertex " + std::to_string(i) + " at (" + FormatNumber(p.x) + ", " +
          FormatNumber(p.y) + ", " + FormatNumber(p.z) +
          ") m lies outside the category's canonical box: the box no longer contains every "
          "garment (sim/garment/canonical_box.cc)");
  }
  g->nocs = ComputeNocs(g->worn_positions, g->canonical_box);
  return Status::Ok();
}

}  // namespace

StatusOr<GarmentAsset> MakeProceduralGarment(const GarmentOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  VRG_ASSIGN_OR_RETURN(const GarmentParams params,
                       SampleParams(options.category, options.seed, options.overrides));

  // Mesh the pattern, adjusting the edge length until the welded vertex count is close to the
  // target. Vertex density ~ 1/h^2, so h scales with sqrt(count/target).
  const double area = BuildOutline(options.category, params, 0.005).SignedArea();
  double h = std::sqrt(4.0 * area / (std::sqrt(3.0) * 0.6 * options.target_vertices));
  PatternMesh best;
  Outline best_outline;
  int64_t best_error = -1;
  constexpr int kMaxAttempts = 6;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    Outline outline = BuildOutline(options.category, params, 0.75 * h);
    PatternMesherOptions mo;
    mo.max_edge_m = h;
    mo.smoothing_iterations = options.smoothing_iterations;
    VRG_ASSIGN_OR_RETURN(PatternMesh mesh, MeshPattern(outline, mo));
    const int64_t count = WeldedVertexCount(mesh);
    const int64_t error = std::llabs(count - options.target_vertices);
    if (best_error < 0 || error < best_error) {
      best_error = error;
      best = std::move(mesh);
      best_outline = std::move(outline);
    }
    if (error <= options.target_vertices / 50) break;  // within 2 %
    h *= std::sqrt(static_cast<double>(count) / options.target_vertices);
  }

  // Front panel = every pattern vertex; back panel = a copy of every non-seam vertex.
  const int32_t n2 = static_cast<int32_t>(best.vertices.size());
  std::vector<int32_t> back(n2);
  int32_t next = n2;
  for (int32_t i = 0; i < n2; ++i) back[i] = best.on_seam[i] ? i : next++;
  const int32_t n = next;

  GarmentAsset g;
  g.category = options.category;
  g.source = "procedural";
  g.seed = options.seed;
  g.params = params;
  g.layer_gap_m = options.layer_gap_m;
  g.canonical_box = CanonicalBox(options.category);
  g.rest_positions.resize(n);
  g.vertex_panel.resize(n);
  g.vertex_region.resize(n);
  g.twin.resize(n);
  for (int32_t i = 0; i < n2; ++i) {
    const Vec2d& p = best.vertices[i];
    const double half_gap =
        0.5 * options.layer_gap_m * GapProfile(best_outline.DistanceToSeam(p) / options.gap_ramp_m);
    const Region region = RegionAt(options.category, params, p);
    const int32_t b = back[i];
    g.rest_positions[i] = ToFloat(Vec3d(p.x, best.on_seam[i] ? 0.0 : -half_gap, p.y));
    g.vertex_panel[i] = best.on_seam[i] ? Panel::kSeam : Panel::kFront;
    g.vertex_region[i] = region;
    g.twin[i] = b;
    if (b != i) {
      g.rest_positions[b] = ToFloat(Vec3d(p.x, half_gap, p.y));
      g.vertex_panel[b] = Panel::kBack;
      g.vertex_region[b] = region;
      g.twin[b] = i;
    }
  }
  // Front faces keep the pattern's counter-clockwise order (outward normal -y); back faces are
  // reversed (outward normal +y), so the welded surface is consistently oriented.
  g.faces.reserve(2 * best.faces.size());
  for (const auto& f : best.faces) g.faces.push_back(f);
  for (const auto& f : best.faces) g.faces.push_back({back[f[0]], back[f[2]], back[f[1]]});

  VRG_RETURN_IF_ERROR(AddWornShapeAndNocs(options, params, &g));
  return g;
}

}  // namespace vrg
