#include "sim/cloth/self_collision.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "sim/cloth/box_scan.h"

namespace vrg {
namespace {

// A triangle whose box covers more cells is left out of the hash (and counted): an exploded one.
// 6 x 6 x 6: a triangle at twice its rest size, turned diagonally to the grid, covers up to ~100
// cells with the skin (measured: 72-98 on a Skirt flung a fifth time, max strain 1.95), and
// leaving such a triangle out would miss its collisions.
constexpr int kMaxCellsPerTriangle = 216;
constexpr uint32_t kChunk = 128;  // bucket entries box-tested per batch
constexpr int kProbePasses = 8;   // a list with a skin must last this many passes to pay off

// Whether any vertex of `x` is farther than sqrt(limit2) from `ref`. A NaN on either side counts
// as moved: a vertex left out of a list while non-finite is back in once the guard repaired it.
bool MovedMoreThan(const std::vector<Vec3d>& ref, const Vec3d* x, double limit2) {
  for (size_t p = 0; p < ref.size(); ++p) {
    const Vec3d d = x[p] - ref[p];
    if (!(Dot(d, d) <= limit2)) return true;
  }
  return false;
}

int64_t CellOf(double x, double cell) { return static_cast<int64_t>(std::floor(x / cell)); }
int32_t Cell(double x, double inv_cell) { return static_cast<int32_t>(std::floor(x * inv_cell)); }

}  // namespace

Vec3d ClosestPointBarycentric(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (Voronoi regions of the triangle).
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3d bp = p - b;
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {1 - t, t, 0};
  }
  const Vec3d cp = p - c;
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {1 - t, 0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - t, t};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

SelfCollision::SelfCollision(const std::vector<Vec3d>& rest,
                             const std::vector<std::array<int32_t, 3>>& faces,
                             const std::vector<uint8_t>& vertex_side, double mean_edge_m,
                             double thickness_m, double skin_m)
    : rest_(rest),
      faces_(faces),
      vertex_side_(vertex_side),
      skin_(std::max(skin_m, 0.0)),
      cell_(std::max(mean_edge_m + thickness_m + skin_, 1e-3)),
      near_rest_m_(2 * mean_edge_m) {
  // A triangle is on a panel side if its vertices are (seam vertices belong to both sides).
  face_side_.resize(faces.size());
  face_rest_centroid_.resize(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    uint8_t side = kSideSeam;
    for (int32_t i : faces[f]) {
      const uint8_t s = vertex_side[i];
      if (s == kSideUnknown || (side != kSideSeam && s != kSideSeam && s != side)) {
        side = kSideUnknown;
        break;
      }
      if (s != kSideSeam) side = s;
    }
    face_side_[f] = side;
    const Vec3d c = (rest[faces[f][0]] + rest[faces[f][1]] + rest[faces[f][2]]) / 3.0;
    face_rest_centroid_[f] = {static_cast<float>(c.x), static_cast<float>(c.y),
                              static_cast<float>(c.z)};
  }
  inv_cell_ = 1.0 / cell_;
  table_size_ = 1;
  while (table_size_ < 4 * faces.size() + 16) table_size_ <<= 1;
  mask_ = table_size_ - 1;
  bucket_start_.assign(table_size_ + 1, 0);
  bucket_fill_.assign(table_size_, 0);
  if (!UseScan(Scan::kAvx2)) UseScan(Scan::kScalar);
  capacity_ = 16 * faces.size() + 64;
  for (std::vector<float>& b : box_) b.assign(capacity_ + kPad, 0.0f);
  face_.assign(capacity_ + kPad, 0);
  entry_bucket_.assign(capacity_ + 8, 0);
  entry_face_.assign(capacity_ + 8, 0);
  tri_cells_.assign(faces.size(), {0, 0, 0, 0, 0, 0});
  tri_box_.assign(faces.size(), {0, 0, 0, 0, 0, 0});
  // Within thickness + skin a vertex of a four-layer fold has ~56 triangles (a 2,000-vertex Top
  // after two folds, measured), a heap a few dozen; a skinned list that still overflows is rebuilt
  // without the skin.
  candidates_.assign(96 * rest.size() + 64, Candidate{});
  x_built_.assign(rest.size(), Vec3d(0, 0, 0));
  x_probe_.assign(rest.size(), Vec3d(0, 0, 0));
}

bool SelfCollision::UseScan(Scan scan) {
  if (scan == Scan::kAvx2 && !CpuHasAvx2()) return false;
  scan_ = scan;
  return true;
}

bool SelfCollision::Build(double reach, const Vec3d* x, SelfCollisionStats* stats) {
  const size_t entries = HashTriangles(reach, x, stats);
  const bool filled = FillBuckets(entries, stats);
  const bool listed = ListCandidates(x);
  built_ = true;
  return filled && listed;
}

inline int64_t SelfCollision::TriangleCells(int32_t f, double reach, const Vec3d* x) {
  const auto& tri = faces_[f];
  const Vec3d& a = x[tri[0]];
  const Vec3d& b = x[tri[1]];
  const Vec3d& c = x[tri[2]];
  std::array<int32_t, 6>& r = tri_cells_[f];
  std::array<float, 6>& box = tri_box_[f];
  if (!std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z + c.x + c.y + c.z)) {
    r = {0, 0, 0, -1, -1, -1};  // empty range: left out
    return 0;
  }
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min({a[k], b[k], c[k]}) - reach;
    const double hi = std::max({a[k], b[k], c[k]}) + reach;
    box[k] = static_cast<float>(lo);
    box[k + 3] = static_cast<float>(hi);
    r[k] = Cell(lo, inv_cell_);
    r[k + 3] = Cell(hi, inv_cell_);
  }
  const int64_t cells = int64_t{r[3] - r[0] + 1} * (r[4] - r[1] + 1) * (r[5] - r[2] + 1);
  if (cells > kMaxCellsPerTriangle) {
    r[3] = r[0] - 1;  // an exploded triangle: leave it out
    return 0;
  }
  return cells;
}

size_t SelfCollision::HashTriangles(double reach, const Vec3d* x, SelfCollisionStats* stats) {
  const size_t nf = faces_.size();
  std::fill(bucket_start_.begin(), bucket_start_.end(), 0);
  // Pass 1: cell ranges, bucket counts, and the entries (bucket, face) in fill order: by face,
  // then cell (x, y, z) lexicographically.
  size_t entries = 0;  // entries found; those past entry_bucket_'s end are not kept
  const size_t entry_room = entry_bucket_.size() - 8;
  // Counts and keeps a cell's entry; `valid` 0 leaves it out without a branch (its count goes to
  // bucket_start_[0], cleared below).
  auto add = [&](uint32_t bucket, int32_t f, uint32_t valid) {
    ++bucket_start_[(bucket + 1) & (0u - valid)];
    entry_bucket_[entries] = bucket;
    entry_face_[entries] = f;
    entries += valid;
  };
  for (size_t fi = 0; fi < nf; ++fi) {
    const int32_t f = static_cast<int32_t>(fi);
    const int64_t cells = TriangleCells(f, reach, x);
    if (cells == 0) {
      ++stats->overflow;
      continue;
    }
    const std::array<int32_t, 6>& r = tri_cells_[f];
    if (entries >= entry_room) {  // entry_bucket_ is full: count only (pass 2 recomputes)
      for (int32_t ix = r[0]; ix <= r[3]; ++ix) {
        for (int32_t iy = r[1]; iy <= r[4]; ++iy) {
          for (int32_t iz = r[2]; iz <= r[5]; ++iz) ++bucket_start_[Hash(ix, iy, iz) + 1];
        }
      }
      entries += static_cast<size_t>(cells);
      continue;
    }
    const uint32_t nx = static_cast<uint32_t>(r[3] - r[0]), ny = static_cast<uint32_t>(r[4] - r[1]),
                   nz = static_cast<uint32_t>(r[5] - r[2]);
    if ((nx | ny | nz) <= 1) {
      // At most 2 cells along each axis (nearly every triangle): all 8 without a branch.
      const uint32_t hx[2] = {static_cast<uint32_t>(r[0]) * 73856093u,
                              static_cast<uint32_t>(r[0] + 1) * 73856093u};
      const uint32_t hy[2] = {static_cast<uint32_t>(r[1]) * 19349663u,
                              static_cast<uint32_t>(r[1] + 1) * 19349663u};
      const uint32_t hz[2] = {static_cast<uint32_t>(r[2]) * 83492791u,
                              static_cast<uint32_t>(r[2] + 1) * 83492791u};
      for (uint32_t i = 0; i < 2; ++i) {
        for (uint32_t j = 0; j < 2; ++j) {
          for (uint32_t k = 0; k < 2; ++k) {
            add((hx[i] ^ hy[j] ^ hz[k]) & mask_, f, (i <= nx) & (j <= ny) & (k <= nz));
          }
        }
      }
    } else {
      for (int32_t ix = r[0]; ix <= r[3]; ++ix) {
        for (int32_t iy = r[1]; iy <= r[4]; ++iy) {
          for (int32_t iz = r[2]; iz <= r[5]; ++iz) {
            if (entries < entry_room) {
              add(Hash(ix, iy, iz), f, 1);
            } else {
              ++bucket_start_[Hash(ix, iy, iz) + 1];
              ++entries;
            }
          }
        }
      }
    }
  }
  return entries;
}

bool SelfCollision::FillBuckets(size_t entries, SelfCollisionStats* stats) {
  bool full = false;
  const size_t nf = faces_.size();
  const size_t entry_room = entry_bucket_.size() - 8;
  bucket_start_[0] = 0;
  for (uint32_t i = 0; i < table_size_; ++i) bucket_start_[i + 1] += bucket_start_[i];
  // Pass 2: fill (entries beyond capacity are dropped and counted).
  std::copy(bucket_start_.begin(), bucket_start_.end() - 1, bucket_fill_.begin());
  auto fill = [&](uint32_t bucket, int32_t f) {
    const uint32_t slot = bucket_fill_[bucket]++;
    if (slot < capacity_) {
      face_[slot] = f;
    } else {
      ++stats->overflow;
      full = true;
    }
  };
  if (entries <= entry_room) {
    for (size_t e = 0; e < entries; ++e) fill(entry_bucket_[e], entry_face_[e]);
  } else {  // not all were kept: the cells again, in the same order
    for (size_t f = 0; f < nf; ++f) {
      const std::array<int32_t, 6>& r = tri_cells_[f];
      for (int32_t ix = r[0]; ix <= r[3]; ++ix) {
        for (int32_t iy = r[1]; iy <= r[4]; ++iy) {
          for (int32_t iz = r[2]; iz <= r[5]; ++iz) fill(Hash(ix, iy, iz), static_cast<int32_t>(f));
        }
      }
    }
  }

  // The boxes beside their faces, in slot order: one store per entry above rather than seven.
  const size_t filled = std::min<size_t>(bucket_start_[table_size_], capacity_);
  for (size_t slot = 0; slot < filled; ++slot) {
    const std::array<float, 6>& box = tri_box_[face_[slot]];
    for (int k = 0; k < 6; ++k) box_[k][slot] = box[k];
  }
  return !full;
}

bool SelfCollision::ListCandidates(const Vec3d* x) {
  bool full = false;
  // Candidates: each vertex against the triangles hashed to its cell (boxes were expanded by the
  // reach, so one cell suffices), less pattern neighbours and the triangles around it.
  num_candidates_ = 0;
  const int32_t n = static_cast<int32_t>(rest_.size());
  const float near2 = static_cast<float>(near_rest_m_ * near_rest_m_);
  for (int32_t p = 0; p < n; ++p) {
    const Vec3d xp = x[p];
    x_built_[p] = xp;
    if (!std::isfinite(xp.x + xp.y + xp.z)) continue;
    const uint32_t bucket =
        Hash(Cell(xp.x, inv_cell_), Cell(xp.y, inv_cell_), Cell(xp.z, inv_cell_));
    const uint32_t end =
        std::min<uint32_t>(bucket_start_[bucket + 1], static_cast<uint32_t>(capacity_));
    const float px = static_cast<float>(xp.x), py = static_cast<float>(xp.y),
                pz = static_cast<float>(xp.z);
    const float rx = static_cast<float>(rest_[p].x), ry = static_cast<float>(rest_[p].y),
                rz = static_cast<float>(rest_[p].z);
    const uint8_t side = vertex_side_[p];
    for (uint32_t chunk = bucket_start_[bucket]; chunk < end; chunk += kChunk) {
      // Cheap reject: outside the triangle's box expanded by the reach. Most entries fail, so the
      // survivors are compacted first, in order (no mispredicted branches).
      int32_t hits[kChunk + kPad];
      const uint32_t chunk_end = std::min(end, chunk + kChunk);
      const int count =
          scan_ == Scan::kAvx2
              ? ScanPointAvx2(box_, face_.data(), chunk, chunk_end, px, py, pz, hits)
              : ScanPointScalar(box_, face_.data(), chunk, chunk_end, px, py, pz, hits);
      for (int h = 0; h < count; ++h) {
        const int32_t f = hits[h];
        // Same panel side and close in the pattern: a neighbour that bending keeps apart.
        const std::array<float, 3>& rc = face_rest_centroid_[f];
        const uint8_t fside = face_side_[f];
        const float dx = rx - rc[0], dy = ry - rc[1], dz = rz - rc[2];
        const bool same_side = side != kSideUnknown && fside != kSideUnknown &&
                               (side == kSideSeam || fside == kSideSeam || side == fside);
        if (same_side && dx * dx + dy * dy + dz * dz < near2) continue;
        const auto& tri = faces_[f];
        if (tri[0] == p || tri[1] == p || tri[2] == p) continue;
        if (num_candidates_ == candidates_.size()) {
          full = true;
          continue;
        }
        candidates_[num_candidates_++] = {p, tri[0], tri[1], tri[2]};
      }
    }
  }
  return !full;
}

void SelfCollision::UpdateList(double t, const Vec3d* x, SelfCollisionStats* out) {
  SelfCollisionStats& stats = *out;
  // Reuse the list while every vertex stays within half the skin of where it was at the build.
  const double limit2 = 0.25 * skin_ * skin_;
  bool rebuild =
      !built_ || built_skin_ <= 0 || t != built_thickness_ || MovedMoreThan(x_built_, x, limit2);
  if (skin_ > 0) {
    if (fast_) {
      if (++probe_passes_ >= kProbePasses) {
        // Slow again if a list with a skin would have lasted the probe interval.
        if (!MovedMoreThan(x_probe_, x, limit2)) fast_ = false;
        std::copy(x, x + x_probe_.size(), x_probe_.begin());
        probe_passes_ = 0;
      }
    } else if (rebuild && built_ && passes_since_build_ < kProbePasses) {
      fast_ = true;
      std::copy(x, x + x_probe_.size(), x_probe_.begin());
      probe_passes_ = 0;
    }
    if (!fast_ && built_skin_ <= 0) rebuild = true;
  }
  if (rebuild) {
    double skin = fast_ ? 0.0 : skin_;
    const int64_t overflow_before = stats.overflow;
    bool complete = Build(t + skin, x, &stats);
    if (!complete && skin > 0) {
      // Too many pairs within the skin (a deep stack): go without it until a probe says otherwise.
      skin = 0;
      fast_ = true;
      std::copy(x, x + x_probe_.size(), x_probe_.begin());
      probe_passes_ = 0;
      stats.overflow = overflow_before;
      complete = Build(t, x, &stats);
    }
    if (!complete) ++stats.overflow;
    build_overflow_ = stats.overflow;
    built_thickness_ = t;
    built_skin_ = skin;
    passes_since_build_ = 0;
    stats.rebuilt = true;
  } else {
    stats.overflow = build_overflow_;  // what the reused list lacks, counted on every pass
  }
  ++passes_since_build_;
  stats.fast_motion = fast_;
  stats.listed_pairs = static_cast<int64_t>(num_candidates_);
}

// Whether pair k survives the rejects (1) or is certainly farther than t apart (0).
inline uint32_t SelfCollision::NearPair(size_t k, double t2, double r, const Vec3d* x) const {
  const Candidate& cand = candidates_[k];
  const Vec3d& a = x[cand.a];
  const Vec3d& b = x[cand.b];
  const Vec3d& c = x[cand.c];
  const Vec3d& xp = x[cand.vertex];
  // Plane reject: a point farther than t from the triangle's plane is farther from the triangle
  // (a zero-area triangle goes on to its edges).
  const Vec3d nrm_raw = Cross(b - a, c - a);
  const double plane = Dot(xp - a, nrm_raw);
  const double n2 = Dot(nrm_raw, nrm_raw);
  const bool off_plane = (n2 > 0) & (plane * plane >= t2 * n2);
  // Box reject: a point more than t outside the triangle's box along an axis is farther than t
  // from the triangle. Of the pairs near the plane, ~40 % lie beside the triangle (two layers
  // lying on each other); the margin keeps rounding from rejecting a pair the exact test keeps.
  const bool off_box =
      (xp.x < std::min({a.x, b.x, c.x}) - r) | (xp.x > std::max({a.x, b.x, c.x}) + r) |
      (xp.y < std::min({a.y, b.y, c.y}) - r) | (xp.y > std::max({a.y, b.y, c.y}) + r) |
      (xp.z < std::min({a.z, b.z, c.z}) - r) | (xp.z > std::max({a.z, b.z, c.z}) + r);
  return static_cast<uint32_t>(!(off_plane | off_box));
}

// With the start positions known: a vertex that crossed the inside of the triangle in this substep
// (it now lies on the other side of the triangle's plane than it started) is pushed back to the
// side it started on, `dist` then counting as negative, instead of further to the wrong side.
inline void SelfCollision::CrossedBack(int32_t p, const std::array<int32_t, 3>& tri, const Vec3d& w,
                                       Vec3d* nrm, double* dist) const {
  constexpr double kInterior = 1e-3;  // barycentric weights: the closest point is on the face
  if (std::min({w.x, w.y, w.z}) < kInterior) return;
  const Vec3d* x0 = x_start_;
  const Vec3d side0_normal = Cross(x0[tri[1]] - x0[tri[0]], x0[tri[2]] - x0[tri[0]]);
  const double side0 = Dot(x0[p] - x0[tri[0]], side0_normal);
  if (side0 == 0 || Dot(*nrm, side0_normal) * side0 >= 0) return;
  *nrm = -*nrm;
  *dist = -*dist;
}

// The exact test and, when the pair is closer than t, the correction; true if it corrected.
inline bool SelfCollision::ResolvePair(size_t k, const PairParams& pp, const double* inv_mass,
                                       Vec3d* x, Vec3d* v, SelfCollisionStats* stats) const {
  const double t = pp.t, t2 = pp.t2, exclusion = pp.exclusion, friction = pp.friction;
  const Candidate& cand = candidates_[k];
  const int32_t p = cand.vertex;
  const std::array<int32_t, 3> tri = {cand.a, cand.b, cand.c};
  const Vec3d& a = x[tri[0]];
  const Vec3d& b = x[tri[1]];
  const Vec3d& c = x[tri[2]];
  ++stats->candidate_pairs;
  const Vec3d w = ClosestPointBarycentric(x[p], a, b, c);
  const Vec3d q = a * w.x + b * w.y + c * w.z;
  const Vec3d d = x[p] - q;
  const double dist2 = Dot(d, d);
  if (!(dist2 < t2)) return false;  // also skips NaN
  // Neighbours in the rest pose never collide.
  const Vec3d q_rest = rest_[tri[0]] * w.x + rest_[tri[1]] * w.y + rest_[tri[2]] * w.z;
  if (Norm(rest_[p] - q_rest) < exclusion) return false;
  double dist = std::sqrt(dist2);
  Vec3d nrm;
  if (dist > 1e-9) {
    nrm = d / dist;
  } else {
    nrm = Normalized(Cross(b - a, c - a));
  }
  if (x_start_ != nullptr) CrossedBack(p, tri, w, &nrm, &dist);
  const double im_p = inv_mass[p];
  const double im_t =
      w.x * w.x * inv_mass[tri[0]] + w.y * w.y * inv_mass[tri[1]] + w.z * w.z * inv_mass[tri[2]];
  const double im_sum = im_p + im_t;
  if (im_sum <= 0) return false;
  // Position: move both sides apart along the normal, by inverse mass. No vertex moves further
  // than the overlap: a triangle whose only free vertex has a small barycentric weight (its
  // others held by a hand, the vertex too) would otherwise throw that vertex (t - dist) / w away.
  const double im_eff =
      std::max({im_sum, w.x * inv_mass[tri[0]], w.y * inv_mass[tri[1]], w.z * inv_mass[tri[2]]});
  const double s = (t - dist) / im_eff;
  x[p] += nrm * (s * im_p);
  x[tri[0]] += nrm * (-s * w.x * inv_mass[tri[0]]);
  x[tri[1]] += nrm * (-s * w.y * inv_mass[tri[1]]);
  x[tri[2]] += nrm * (-s * w.z * inv_mass[tri[2]]);
  // Velocity: remove the approaching normal component, damp the tangential one.
  const Vec3d vt_tri = v[tri[0]] * w.x + v[tri[1]] * w.y + v[tri[2]] * w.z;
  const Vec3d rel = v[p] - vt_tri;
  const double vn = Dot(rel, nrm);
  Vec3d impulse(0, 0, 0);
  if (vn < 0) impulse = nrm * (-vn);
  const Vec3d tangential = rel - nrm * vn;
  impulse += tangential * (-friction);
  const Vec3d kk = impulse / im_eff;
  v[p] += kk * im_p;
  v[tri[0]] += kk * (-w.x * inv_mass[tri[0]]);
  v[tri[1]] += kk * (-w.y * inv_mass[tri[1]]);
  v[tri[2]] += kk * (-w.z * inv_mass[tri[2]]);
  ++stats->corrections;
  return true;
}

SelfCollisionStats SelfCollision::Resolve(double t, double rest_exclusion, double friction,
                                          const double* inv_mass, Vec3d* x, Vec3d* v,
                                          const Vec3d* x_start) {
  SelfCollisionStats stats;
  x_start_ = x_start;
  UpdateList(t, x, &stats);
  // Narrow phase, in list order (vertex by vertex, as built): deterministic. Most listed pairs
  // fail the cheap rejects, and a branch on each would be mispredicted often, so the rejects are
  // evaluated without branches for a batch of pairs at a time, and only the survivors go on to the
  // exact test. A correction moves vertices that later pairs of the batch may share, so the batch
  // starts again after every correction: each pair is tested on the positions it would see if the
  // pairs were taken one at a time.
  const PairParams pp{t, t * t, t * rest_exclusion, friction};
  const double r = t + 1e-9;
  auto near = [&](size_t k) { return NearPair(k, pp.t2, r, x); };
  auto resolve = [&](size_t k) { return ResolvePair(k, pp, inv_mass, x, v, &stats); };
  if (!batched_rejects_) {  // the reference: one pair at a time
    for (size_t k = 0; k < num_candidates_; ++k) {
      if (near(k)) resolve(k);
    }
    return stats;
  }
  constexpr size_t kBatch = 4;
  size_t k = 0;
  while (k < num_candidates_) {
    const size_t end = std::min(num_candidates_, k + kBatch);
    uint32_t survivors = 0;
    for (size_t i = k; i < end; ++i) survivors |= near(i) << (i - k);
    size_t next = end;
    while (survivors != 0) {
      const size_t i = k + static_cast<size_t>(__builtin_ctz(survivors));
      survivors &= survivors - 1;
      if (resolve(i)) {
        next = i + 1;  // the batch again from the next pair, on the corrected positions
        break;
      }
    }
    k = next;
  }
  return stats;
}

int64_t CountCloseVertexPairs(const std::vector<Vec3d>& rest, const std::vector<Vec3d>& x,
                              double distance_m, double min_rest_distance_m) {
  // Diagnostic, not in the step loop: a plain hash map of cells is fine here.
  const double cell = distance_m;
  std::unordered_map<uint64_t, std::vector<int32_t>> grid;
  auto key = [&](int64_t i, int64_t j, int64_t k) {
    return (static_cast<uint64_t>(i) & 0x1FFFFF) | ((static_cast<uint64_t>(j) & 0x1FFFFF) << 21) |
           ((static_cast<uint64_t>(k) & 0x1FFFFF) << 42);
  };
  for (size_t p = 0; p < x.size(); ++p) {
    if (!std::isfinite(x[p].x + x[p].y + x[p].z)) continue;
    grid[key(CellOf(x[p].x, cell), CellOf(x[p].y, cell), CellOf(x[p].z, cell))].push_back(
        static_cast<int32_t>(p));
  }
  int64_t count = 0;
  for (size_t p = 0; p < x.size(); ++p) {
    if (!std::isfinite(x[p].x + x[p].y + x[p].z)) continue;
    const int64_t ci = CellOf(x[p].x, cell), cj = CellOf(x[p].y, cell), ck = CellOf(x[p].z, cell);
    for (int64_t di = -1; di <= 1; ++di) {
      for (int64_t dj = -1; dj <= 1; ++dj) {
        for (int64_t dk = -1; dk <= 1; ++dk) {
          auto it = grid.find(key(ci + di, cj + dj, ck + dk));
          if (it == grid.end()) continue;
          for (int32_t q : it->second) {
            if (q <= static_cast<int32_t>(p)) continue;
            if (Norm(x[p] - x[q]) < distance_m && Norm(rest[p] - rest[q]) >= min_rest_distance_m) {
              ++count;
            }
          }
        }
      }
    }
  }
  return count;
}

}  // namespace vrg
