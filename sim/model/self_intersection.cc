#include "sim/model/self_intersection.h"

#include <algorithm>
#include <cmath>

namespace vrg {
namespace {

constexpr double kGridPerMetre = 16777216.0;  // 2^24
constexpr double kMaxAbsM = 64;
// A triangle or edge whose box covers more grid cells than this is tested against every edge or
// triangle instead (an exploded mesh), so the grid stays small.
constexpr int64_t kMaxCells = 64;

__extension__ typedef __int128 Int128;  // GCC and Clang on 64-bit targets

// The sign of det[b - a, c - a, d - a]: > 0 when d lies on the side of plane (a, b, c) that its
// normal (b - a) x (c - a) points to. Filtered exact: the differences of grid coordinates (below
// 2^32) are exact in double, and the determinant's rounding error is below 8 eps times its
// permanent (Shewchuk 1997); only when |det| is within 1e-14 of the permanent is it recomputed in
// 128-bit integers (coordinates below 2^31 give products below 2^96).
int Orient(const std::array<int64_t, 3>& a, const std::array<int64_t, 3>& b,
           const std::array<int64_t, 3>& c, const std::array<int64_t, 3>& d) {
  const double bx = static_cast<double>(b[0] - a[0]), by = static_cast<double>(b[1] - a[1]),
               bz = static_cast<double>(b[2] - a[2]);
  const double cx = static_cast<double>(c[0] - a[0]), cy = static_cast<double>(c[1] - a[1]),
               cz = static_cast<double>(c[2] - a[2]);
  const double dx = static_cast<double>(d[0] - a[0]), dy = static_cast<double>(d[1] - a[1]),
               dz = static_cast<double>(d[2] - a[2]);
  const double m1 = cy * dz - cz * dy, m2 = cx * dz - cz * dx, m3 = cx * dy - cy * dx;
  const double det = bx * m1 - by * m2 + bz * m3;
  const double permanent = std::abs(bx) * (std::abs(cy * dz) + std::abs(cz * dy)) +
                           std::abs(by) * (std::abs(cx * dz) + std::abs(cz * dx)) +
                           std::abs(bz) * (std::abs(cx * dy) + std::abs(cy * dx));
  if (std::abs(det) > 1e-14 * permanent) return det > 0 ? 1 : -1;
  const Int128 ibx = b[0] - a[0], iby = b[1] - a[1], ibz = b[2] - a[2];
  const Int128 icx = c[0] - a[0], icy = c[1] - a[1], icz = c[2] - a[2];
  const Int128 idx = d[0] - a[0], idy = d[1] - a[1], idz = d[2] - a[2];
  const Int128 exact =
      ibx * (icy * idz - icz * idy) - iby * (icx * idz - icz * idx) + ibz * (icx * idy - icy * idx);
  return (exact > 0) - (exact < 0);
}

using Box = SelfIntersectionCounter::Box;

template <size_t N>
Box BoxOf(const std::array<int64_t, 3>* const (&p)[N]) {
  Box b{*p[0], *p[0]};
  for (size_t i = 1; i < N; ++i) {
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], (*p[i])[k]);
      b.hi[k] = std::max(b.hi[k], (*p[i])[k]);
    }
  }
  return b;
}

uint32_t CellHash(int64_t i, int64_t j, int64_t k, uint32_t mask) {
  return (static_cast<uint32_t>(i) * 73856093u ^ static_cast<uint32_t>(j) * 19349663u ^
          static_cast<uint32_t>(k) * 83492791u) &
         mask;
}

// The cells a box covers (cell size `cell` grid units), or -1 when more than kMaxCells.
int64_t CellRange(const Box& b, int64_t cell, std::array<int64_t, 6>* r) {
  int64_t n = 1;
  for (int k = 0; k < 3; ++k) {
    (*r)[k] = b.lo[k] / cell - (b.lo[k] < 0 && b.lo[k] % cell != 0);
    (*r)[k + 3] = b.hi[k] / cell - (b.hi[k] < 0 && b.hi[k] % cell != 0);
    n *= (*r)[k + 3] - (*r)[k] + 1;
    if (n > kMaxCells) return -1;
  }
  return n;
}

}  // namespace

SelfIntersectionCounter::SelfIntersectionCounter(const std::vector<std::array<int32_t, 3>>& faces)
    : faces_(faces) {
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      edges_.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  piercing_.assign(edges_.size(), 0);
  last_edge_.assign(faces.size(), -1);
}

bool SelfIntersectionCounter::Snap(const double* p, Point* q) const {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(p[k]) || std::abs(p[k]) > kMaxAbsM) return false;
    (*q)[k] = std::llround(p[k] * kGridPerMetre);
  }
  return true;
}

void SelfIntersectionCounter::SnapAll(const std::vector<double>& xyz, SelfIntersection* r) {
  const size_t n = xyz.size() / 3;
  q_.resize(n);
  valid_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    valid_[i] = Snap(&xyz[3 * i], &q_[i]);
    r->skipped_vertices += !valid_[i];
  }
}

// Segment pq crosses triangle abc when p and q lie strictly on opposite sides of its plane and
// the line pq passes strictly inside it: the three orientations of pq with its edges agree.
bool SelfIntersectionCounter::Pierces(const std::array<int32_t, 2>& e,
                                      const std::array<int32_t, 3>& t) const {
  const Point &p = q_[e[0]], &q = q_[e[1]];
  const Point &a = q_[t[0]], &b = q_[t[1]], &c = q_[t[2]];
  const int sp = Orient(a, b, c, p), sq = Orient(a, b, c, q);
  if (sp == 0 || sq == 0 || sp == sq) return false;
  const int s1 = Orient(p, q, a, b);
  if (s1 == 0) return false;
  return Orient(p, q, b, c) == s1 && Orient(p, q, c, a) == s1;
}

bool SelfIntersectionCounter::UsableEdge(size_t ei) const {
  return valid_[edges_[ei][0]] && valid_[edges_[ei][1]];
}

bool SelfIntersectionCounter::UsableFace(size_t fi) const {
  const auto& t = faces_[fi];
  return valid_[t[0]] && valid_[t[1]] && valid_[t[2]];
}

void SelfIntersectionCounter::TestPair(size_t ei, size_t fi, SelfIntersection* r) {
  const auto& e = edges_[ei];
  const auto& t = faces_[fi];
  if (e[0] == t[0] || e[0] == t[1] || e[0] == t[2] || e[1] == t[0] || e[1] == t[1] || e[1] == t[2])
    return;  // adjacent: shares a vertex
  if (!Pierces(e, t)) return;
  ++r->pairs;
  piercing_[ei] = 1;
}

int64_t SelfIntersectionCounter::CellSize() const {
  double sum = 0;
  int64_t counted = 0;
  for (size_t ei = 0; ei < edges_.size(); ++ei) {
    if (!UsableEdge(ei)) continue;
    const Point &a = q_[edges_[ei][0]], &b = q_[edges_[ei][1]];
    sum += std::sqrt(static_cast<double>(a[0] - b[0]) * (a[0] - b[0]) +
                     static_cast<double>(a[1] - b[1]) * (a[1] - b[1]) +
                     static_cast<double>(a[2] - b[2]) * (a[2] - b[2]));
    ++counted;
  }
  return std::max<int64_t>(1, counted ? std::llround(sum / counted) : 1);
}

void SelfIntersectionCounter::BuildGrid(int64_t cell) {
  const size_t nf = faces_.size();
  uint32_t table = 1;
  while (table < 2 * nf + 1) table <<= 1;
  mask_ = table - 1;
  big_faces_.clear();
  face_cells_.resize(nf);
  face_boxes_.resize(nf);
  cell_start_.assign(table + 1, 0);
  for (size_t fi = 0; fi < nf; ++fi) {
    const auto& t = faces_[fi];
    std::array<int64_t, 6>& g = face_cells_[fi];
    g = {0, 0, 0, -1, -1, -1};
    if (!UsableFace(fi)) continue;
    const std::array<int64_t, 3>* const pts[3] = {&q_[t[0]], &q_[t[1]], &q_[t[2]]};
    face_boxes_[fi] = BoxOf(pts);
    if (CellRange(face_boxes_[fi], cell, &g) < 0) {
      g = {0, 0, 0, -1, -1, -1};
      big_faces_.push_back(static_cast<int32_t>(fi));
      continue;
    }
    for (int64_t i = g[0]; i <= g[3]; ++i)
      for (int64_t j = g[1]; j <= g[4]; ++j)
        for (int64_t k = g[2]; k <= g[5]; ++k) ++cell_start_[CellHash(i, j, k, mask_) + 1];
  }
  for (uint32_t h = 0; h < table; ++h) cell_start_[h + 1] += cell_start_[h];
  cell_faces_.resize(cell_start_[table]);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t fi = 0; fi < nf; ++fi) {
    const auto& g = face_cells_[fi];
    for (int64_t i = g[0]; i <= g[3]; ++i)
      for (int64_t j = g[1]; j <= g[4]; ++j)
        for (int64_t k = g[2]; k <= g[5]; ++k)
          cell_faces_[cell_fill_[CellHash(i, j, k, mask_)]++] = static_cast<uint32_t>(fi);
  }
}

void SelfIntersectionCounter::TestNearPairs(int64_t cell, SelfIntersection* r) {
  std::fill(last_edge_.begin(), last_edge_.end(), -1);
  for (size_t ei = 0; ei < edges_.size(); ++ei) {
    if (!UsableEdge(ei)) continue;
    const auto& e = edges_[ei];
    const std::array<int64_t, 3>* const pts[2] = {&q_[e[0]], &q_[e[1]]};
    const Box eb = BoxOf(pts);
    auto visit = [&](size_t fi) {
      if (last_edge_[fi] == static_cast<int32_t>(ei)) return;
      last_edge_[fi] = static_cast<int32_t>(ei);
      if (face_boxes_[fi].Overlaps(eb)) TestPair(ei, fi, r);
    };
    std::array<int64_t, 6> g;
    if (CellRange(eb, cell, &g) < 0) {  // an exploded edge: every face
      for (size_t fi = 0; fi < faces_.size(); ++fi) {
        if (UsableFace(fi)) visit(fi);
      }
      continue;
    }
    for (int64_t i = g[0]; i <= g[3]; ++i)
      for (int64_t j = g[1]; j <= g[4]; ++j)
        for (int64_t k = g[2]; k <= g[5]; ++k) {
          const uint32_t h = CellHash(i, j, k, mask_);
          for (uint32_t s = cell_start_[h]; s < cell_start_[h + 1]; ++s) visit(cell_faces_[s]);
        }
    for (const int32_t fi : big_faces_) visit(static_cast<size_t>(fi));
  }
}

SelfIntersection SelfIntersectionCounter::CountSnapped(bool brute_force) {
  SelfIntersection r;
  SnapAll(xyz_, &r);
  std::fill(piercing_.begin(), piercing_.end(), 0);
  if (brute_force) {
    for (size_t ei = 0; ei < edges_.size(); ++ei) {
      if (!UsableEdge(ei)) continue;
      for (size_t fi = 0; fi < faces_.size(); ++fi) {
        if (UsableFace(fi)) TestPair(ei, fi, &r);
      }
    }
  } else {
    const int64_t cell = CellSize();  // the mean edge length (grid units)
    BuildGrid(cell);
    TestNearPairs(cell, &r);
  }
  for (uint8_t p : piercing_) r.intersecting_edges += p;
  return r;
}

void SelfIntersectionTrack::Add(int64_t intersecting_edges) {
  ++frames;
  frames_with_any += intersecting_edges > 0;
  max_edges = std::max(max_edges, intersecting_edges);
  final_edges = intersecting_edges;
}

nlohmann::json SelfIntersectionTrack::ToJson() const {
  return {{"frames", frames},
          {"frames_with_any", frames_with_any},
          {"max_intersecting_edges", max_edges},
          {"final_intersecting_edges", final_edges}};
}

}  // namespace vrg
