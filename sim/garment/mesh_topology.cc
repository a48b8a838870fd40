#include "sim/garment/mesh_topology.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vrg {
namespace {

struct HalfEdge {
  int32_t lo, hi;  // undirected key
  int32_t face;
  bool forward;  // lo -> hi in the face's winding
  bool operator<(const HalfEdge& o) const {
    return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : face < o.face);
  }
};

struct UnionFind {
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t Find(int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(int32_t a, int32_t b) { parent[Find(a)] = Find(b); }
  std::vector<int32_t> parent;
};

}  // namespace

std::array<double, 3> TriangleAnglesDeg(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d p[3] = {a, b, c};
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) {
    const Vec3d u = p[(i + 1) % 3] - p[i], v = p[(i + 2) % 3] - p[i];
    const double nu = Norm(u), nv = Norm(v);
    if (nu == 0 || nv == 0) continue;
    // atan2 of |u x v| and u.v is accurate for small and large angles alike.
    out[i] = std::atan2(Norm(Cross(u, v)), Dot(u, v)) * 180.0 / M_PI;
  }
  return out;
}

namespace {

// Per face: index range, repeated indices, angles and area into `r`; the valid faces' half edges
// into `half` and the vertices they use into `referenced`.
void ScanFaces(const std::vector<Vec3f>& positions,
               const std::vector<std::array<int32_t, 3>>& faces, MeshReport* out,
               std::vector<bool>* valid_out, std::vector<HalfEdge>* half_out,
               std::vector<bool>* referenced_out) {
  MeshReport& r = *out;
  std::vector<bool>& valid = *valid_out;
  std::vector<HalfEdge>& half = *half_out;
  std::vector<bool>& referenced = *referenced_out;
  const int64_t nv = static_cast<int64_t>(positions.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    bool in_range = true;
    for (int32_t i : t) in_range &= i >= 0 && i < nv;
    if (!in_range) {
      if (r.first_out_of_range_face < 0) r.first_out_of_range_face = static_cast<int64_t>(f);
      ++r.out_of_range_faces;
      valid[f] = false;
      continue;
    }
    for (int32_t i : t) referenced[i] = true;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      if (r.first_repeated_index_face < 0) r.first_repeated_index_face = static_cast<int64_t>(f);
      ++r.repeated_index_faces;
      valid[f] = false;
      continue;
    }
    const Vec3d a = ToDouble(positions[t[0]]), b = ToDouble(positions[t[1]]),
                c = ToDouble(positions[t[2]]);
    for (double angle : TriangleAnglesDeg(a, b, c)) {
      if (angle < r.min_angle_deg) {
        r.min_angle_deg = angle;
        r.min_angle_face = static_cast<int64_t>(f);
      }
      r.max_angle_deg = std::max(r.max_angle_deg, angle);
    }
    r.min_area = std::min(r.min_area, 0.5 * Norm(Cross(b - a, c - a)));
    for (int k = 0; k < 3; ++k) {
      const int32_t u = t[k], v = t[(k + 1) % 3];
      half.push_back({std::min(u, v), std::max(u, v), static_cast<int32_t>(f), u < v});
    }
  }
}

// Over the sorted half edges: edges, boundary, inconsistent and non-manifold edges, the mean edge
// length, and the faces joined across edges into `components`; the directed boundary edges into
// `boundary`.
void ScanEdges(const std::vector<Vec3f>& positions, const std::vector<HalfEdge>& half,
               MeshReport* out, UnionFind* components,
               std::vector<std::pair<int32_t, int32_t>>* boundary_out) {
  MeshReport& r = *out;
  std::vector<std::pair<int32_t, int32_t>>& boundary = *boundary_out;
  double edge_length_sum = 0;
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    const size_t count = j - i;
    ++r.edges;
    edge_length_sum += Norm(ToDouble(positions[half[i].hi]) - ToDouble(positions[half[i].lo]));
    if (count == 1) {
      ++r.boundary_edges;
      const HalfEdge& h = half[i];
      boundary.push_back(h.forward ? std::make_pair(h.lo, h.hi) : std::make_pair(h.hi, h.lo));
    } else if (count == 2) {
      if (half[i].forward == half[i + 1].forward) {
        if (r.first_inconsistent_edge[0] < 0) r.first_inconsistent_edge = {half[i].lo, half[i].hi};
        ++r.inconsistent_edges;
      }
    } else {
      if (r.first_nonmanifold_edge[0] < 0) r.first_nonmanifold_edge = {half[i].lo, half[i].hi};
      ++r.nonmanifold_edges;
    }
    for (size_t k = i + 1; k < j; ++k) components->Join(half[i].face, half[k].face);
    i = j;
  }
  r.mean_edge = r.edges ? edge_length_sum / r.edges : 0;
}

// Vertex manifoldness: the faces around a vertex must form one fan (connected through edges that
// contain the vertex).
void CheckVertexFans(int64_t nv, const std::vector<std::array<int32_t, 3>>& faces,
                     const std::vector<bool>& valid, MeshReport* out) {
  MeshReport& r = *out;
  std::vector<std::vector<int32_t>> vertex_faces(static_cast<size_t>(nv));
  for (size_t f = 0; f < faces.size(); ++f) {
    if (!valid[f]) continue;
    for (int32_t i : faces[f]) vertex_faces[i].push_back(static_cast<int32_t>(f));
  }
  for (int64_t v = 0; v < nv; ++v) {
    const auto& vf = vertex_faces[v];
    if (vf.size() <= 1) continue;
    // Faces around v are linked when they share an edge (v, w).
    std::vector<std::pair<int32_t, int32_t>> spokes;  // (other vertex, local face index)
    for (size_t k = 0; k < vf.size(); ++k) {
      for (int32_t w : faces[vf[k]]) {
        if (w != v) spokes.push_back({w, static_cast<int32_t>(k)});
      }
    }
    std::sort(spokes.begin(), spokes.end());
    UnionFind fan(vf.size());
    for (size_t k = 1; k < spokes.size(); ++k) {
      if (spokes[k].first == spokes[k - 1].first) fan.Join(spokes[k].second, spokes[k - 1].second);
    }
    int fans = 0;
    for (size_t k = 0; k < vf.size(); ++k)
      fans += fan.Find(static_cast<int32_t>(k)) == static_cast<int32_t>(k);
    if (fans > 1) {
      if (r.first_nonmanifold_vertex < 0) r.first_nonmanifold_vertex = v;
      ++r.nonmanifold_vertices;
    }
  }
}

// Boundary loops: follow each directed boundary edge to the one leaving its end vertex.
int CountBoundaryLoops(std::vector<std::pair<int32_t, int32_t>> boundary) {
  int loops = 0;
  std::sort(boundary.begin(), boundary.end());
  std::vector<bool> used(boundary.size(), false);
  for (size_t start = 0; start < boundary.size(); ++start) {
    if (used[start]) continue;
    ++loops;
    size_t e = start;
    while (!used[e]) {
      used[e] = true;
      const int32_t to = boundary[e].second;
      auto it = std::lower_bound(boundary.begin(), boundary.end(), std::make_pair(to, INT32_MIN));
      // Take the first unused edge leaving `to` (a non-manifold vertex may have several).
      while (it != boundary.end() && it->first == to && used[it - boundary.begin()]) ++it;
      if (it == boundary.end() || it->first != to) break;
      e = static_cast<size_t>(it - boundary.begin());
    }
  }
  return loops;
}

}  // namespace

MeshReport AnalyzeMesh(const std::vector<Vec3f>& positions,
                       const std::vector<std::array<int32_t, 3>>& faces) {
  MeshReport r;
  const int64_t nv = static_cast<int64_t>(positions.size());
  r.vertices = nv;
  r.faces = static_cast<int64_t>(faces.size());
  r.min_angle_deg = 180;
  r.min_area = INFINITY;
  std::vector<bool> valid(faces.size(), true);
  std::vector<HalfEdge> half;
  half.reserve(3 * faces.size());
  std::vector<bool> referenced(static_cast<size_t>(nv), false);
  ScanFaces(positions, faces, &r, &valid, &half, &referenced);
  if (r.min_area == INFINITY) r.min_area = 0;
  for (int64_t i = 0; i < nv; ++i) {
    if (!referenced[i]) {
      if (r.first_unreferenced_vertex < 0) r.first_unreferenced_vertex = i;
      ++r.unreferenced_vertices;
    }
  }

  std::sort(half.begin(), half.end());
  UnionFind components(faces.size());
  std::vector<std::pair<int32_t, int32_t>> boundary;  // directed, for loop tracing
  ScanEdges(positions, half, &r, &components, &boundary);
  for (size_t f = 0; f < faces.size(); ++f) {
    if (valid[f] && components.Find(static_cast<int32_t>(f)) == static_cast<int32_t>(f)) {
      ++r.components;
    }
  }
  CheckVertexFans(nv, faces, valid, &r);
  r.boundary_loops = CountBoundaryLoops(std::move(boundary));
  const int64_t referenced_count = nv - r.unreferenced_vertices;
  r.euler_characteristic =
      referenced_count - r.edges + (r.faces - r.out_of_range_faces - r.repeated_index_faces);
  return r;
}

}  // namespace vrg
