#include "sim/garment/garment_labels.h"

#include <algorithm>
#include <cmath>

namespace vrg {
namespace {

// A face votes for the panel its normal looks to when the normal is this far from the x-z plane
// (|n_y| of the unit normal); steeper side faces do not vote.
constexpr double kVoteNormalY = 0.25;
// Each panel needs this share of the vertices.
constexpr double kMinPanelShare = 0.05;

// -1: the face looks towards -y (front), +1: towards +y (back), 0: to the side. The mesh's
// orientation is made outward first (`flip`).
std::vector<int> FaceVotes(const std::vector<Vec3f>& p,
                           const std::vector<std::array<int32_t, 3>>& faces) {
  double y0 = 0;
  for (const Vec3f& q : p) y0 += q.y;
  y0 /= std::max<size_t>(p.size(), 1);
  std::vector<Vec3d> normal(faces.size());
  double outward = 0;  // > 0 when normals point away from the mid-plane y0
  for (size_t f = 0; f < faces.size(); ++f) {
    const Vec3d a = ToDouble(p[faces[f][0]]), b = ToDouble(p[faces[f][1]]),
                c = ToDouble(p[faces[f][2]]);
    normal[f] = Cross(b - a, c - a);
    outward += normal[f].y * ((a.y + b.y + c.y) / 3 - y0);
  }
  const double flip = outward < 0 ? -1 : 1;
  std::vector<int> vote(faces.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const double n = Norm(normal[f]);
    if (n <= 0) continue;
    const double ny = flip * normal[f].y / n;
    vote[f] = ny < -kVoteNormalY ? -1 : ny > kVoteNormalY ? 1 : 0;
  }
  return vote;
}

// Vertices whose faces do not vote take their neighbours' panel, pass by pass.
void SpreadPanels(const std::vector<std::array<int32_t, 3>>& faces, std::vector<Panel>* panel) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<Panel> next = *panel;
    for (const auto& f : faces) {
      for (int k = 0; k < 3; ++k) {
        const int32_t v = f[k];
        if ((*panel)[v] != Panel::kUnknown) continue;
        for (int e = 1; e < 3; ++e) {
          const Panel q = (*panel)[f[(k + e) % 3]];
          if (q == Panel::kUnknown) continue;
          const Panel now = next[v];
          next[v] = now == Panel::kUnknown || now == q ? q : Panel::kSeam;
        }
      }
    }
    changed = next != *panel;
    *panel = std::move(next);
  }
}

std::vector<Panel> InferPanels(const GarmentAsset& g) {
  const std::vector<int> vote = FaceVotes(g.canonical_positions(), g.faces);
  const size_t n = g.rest_positions.size();
  std::vector<int> fronts(n, 0), backs(n, 0);
  for (size_t f = 0; f < g.faces.size(); ++f) {
    for (int32_t v : g.faces[f]) {
      fronts[v] += vote[f] < 0;
      backs[v] += vote[f] > 0;
    }
  }
  std::vector<Panel> panel(n, Panel::kUnknown);
  for (size_t v = 0; v < n; ++v) {
    if (fronts[v] > 0 && backs[v] > 0)
      panel[v] = Panel::kSeam;
    else if (fronts[v] > 0)
      panel[v] = Panel::kFront;
    else if (backs[v] > 0)
      panel[v] = Panel::kBack;
  }
  SpreadPanels(g.faces, &panel);
  return panel;
}

// Regions in the pattern plane (rest x, z; +x = the wearer's left).
std::vector<Region> InferRegions(const GarmentAsset& g) {
  const std::vector<Vec3f>& p = g.rest_positions;
  std::vector<Region> region(p.size(), Region::kTorso);
  if (p.empty()) return region;
  float zmin = p[0].z, zmax = p[0].z, xmin = p[0].x, xmax = p[0].x;
  for (const Vec3f& q : p) {
    zmin = std::min(zmin, q.z);
    zmax = std::max(zmax, q.z);
    xmin = std::min(xmin, q.x);
    xmax = std::max(xmax, q.x);
  }
  // The middle line: the pattern is symmetric about it (x = 0 for the generator's, not
  // necessarily for an imported mesh).
  const double height = zmax - zmin, width = xmax - xmin, xc = 0.5 * (xmin + xmax);
  if (g.category == Category::kTshirt) {
    // Sleeves lie beyond the hem's half width (the bottom tenth of the garment).
    double hem_half_width = 0;
    for (const Vec3f& q : p)
      if (q.z < zmin + 0.1 * height) hem_half_width = std::max(hem_half_width, std::abs(q.x - xc));
    const double reach = hem_half_width + 0.02 * width;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i].x - xc > reach) region[i] = Region::kLeftSleeve;
      if (p[i].x - xc < -reach) region[i] = Region::kRightSleeve;
    }
  } else if (g.category == Category::kTrousers) {
    // The crotch: the lowest point where an edge crosses the middle line x = 0; the legs hang
    // below it, apart.
    double crotch = zmax;
    for (const auto& f : g.faces) {
      for (int k = 0; k < 3; ++k) {
        const double ax = p[f[k]].x - xc, bx = p[f[(k + 1) % 3]].x - xc;
        const Vec3f a = p[f[k]], b = p[f[(k + 1) % 3]];
        if ((ax < 0) == (bx < 0) || ax == bx) continue;
        const double t = ax / (ax - bx);
        crotch = std::min(crotch, a.z + t * (b.z - a.z));
      }
    }
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i].z < crotch)
        region[i] = p[i].x > xc ? Region::kLeftLeg : Region::kRightLeg;
      else
        region[i] = Region::kPelvis;
    }
  }
  return region;
}

}  // namespace

LabelInference InferGarmentLabels(GarmentAsset* g) {
  LabelInference r;
  const size_t n = g->rest_positions.size();
  g->twin.assign(n, -1);
  g->vertex_region = InferRegions(*g);
  r.regions = true;
  std::vector<Panel> panel = InferPanels(*g);
  const int64_t front = std::count(panel.begin(), panel.end(), Panel::kFront);
  const int64_t back = std::count(panel.begin(), panel.end(), Panel::kBack);
  const double min_count = kMinPanelShare * static_cast<double>(n);
  if (front < min_count || back < min_count) {
    r.why_not =
        "its faces do not split into a front layer (normals towards -y) and a back layer "
        "(towards +y): " +
        std::to_string(front) + " front and " + std::to_string(back) + " back vertices of " +
        std::to_string(n) + " (a single sheet, or not in the canonical frame: see --up)";
    panel.assign(n, Panel::kUnknown);
  } else {
    r.panels = true;
  }
  g->vertex_panel = std::move(panel);
  return r;
}

}  // namespace vrg
