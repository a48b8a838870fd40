#include "sim/cloth/normal_cone_bvh.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vrg {
namespace {

using Axis = std::array<double, 3>;

// The normal cone's axis and the cosine of its half angle over `normals` (made unit); -1 if one
// vanishes.
float ConeOf(Vec3d* unit, int n, std::array<float, 3>* axis) {
  Vec3d sum(0, 0, 0);
  for (int k = 0; k < n; ++k) {
    const double len = Norm(unit[k]);
    if (!(len > 1e-30)) return -1;
    unit[k] = unit[k] / len;
    sum += unit[k];
  }
  const double len = Norm(sum);
  if (!(len > 1e-12)) return -1;
  const Vec3d a = sum / len;
  double cos_half = 1;
  for (int k = 0; k < n; ++k) cos_half = std::min(cos_half, Dot(a, unit[k]));
  *axis = {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z)};
  return static_cast<float>(cos_half);
}

// cos(alpha + theta) for the angle alpha between unit vectors a and b (cos_ab = a . b) and a half
// angle theta (cos_theta), or -1 once the sum reaches 90 degrees (the merge is then unsafe).
float WidenedCos(double cos_ab, float cos_theta) {
  if (cos_theta <= 0 || cos_ab <= 0) return -1;
  const double c = std::min(cos_ab, 1.0);
  const double s = std::sqrt(std::max(0.0, 1 - c * c));
  const double st = std::sqrt(std::max(0.0, 1 - static_cast<double>(cos_theta) * cos_theta));
  return static_cast<float>(c * cos_theta - s * st);
}

}  // namespace

NormalConeBvh::NormalConeBvh(const std::vector<Vec3d>& rest,
                             const std::vector<std::array<int32_t, 3>>& faces,
                             const std::vector<uint8_t>& face_group)
    : faces_(faces) {
  std::vector<std::array<double, 3>> centroid(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const Vec3d c = (rest[faces[f][0]] + rest[faces[f][1]] + rest[faces[f][2]]) / 3.0;
    centroid[f] = {c.x, c.y, c.z};
  }
  std::vector<uint8_t> group = face_group;
  group.resize(faces.size(), 0);
  order_.resize(faces.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(2 * faces.size() / kLeafSize + 2);
  if (!faces.empty()) Build(0, static_cast<int32_t>(faces.size()), centroid, group);
}

int32_t NormalConeBvh::Build(int32_t first, int32_t count,
                             const std::vector<std::array<double, 3>>& centroid,
                             const std::vector<uint8_t>& group) {
  const int32_t index = static_cast<int32_t>(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[index].first = first;
  nodes_[index].count = count;
  nodes_[index].connected = Connected(first, count);
  if (count <= kLeafSize) return index;
  int32_t* begin = order_.data() + first;
  int32_t* end = begin + count;
  // One group against the rest first; then the median of the longest axis.
  const uint8_t g0 = group[*std::min_element(
      begin, end, [&](int32_t a, int32_t b) { return group[a] < group[b]; })];
  int32_t* mid = std::stable_partition(begin, end, [&](int32_t f) { return group[f] == g0; });
  if (mid == begin || mid == end) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const int32_t* f = begin; f != end; ++f) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], centroid[*f][k]);
        hi[k] = std::max(hi[k], centroid[*f][k]);
      }
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k) {
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    }
    mid = begin + count / 2;
    std::nth_element(begin, mid, end, [&](int32_t a, int32_t b) {
      return centroid[a][axis] != centroid[b][axis] ? centroid[a][axis] < centroid[b][axis] : a < b;
    });
  }
  const int32_t left_count = static_cast<int32_t>(mid - begin);
  const int32_t left = Build(first, left_count, centroid, group);
  const int32_t right = Build(first + left_count, count - left_count, centroid, group);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool NormalConeBvh::Connected(int32_t first, int32_t count) const {
  // Union-find over the faces, joined where two share an edge.
  std::vector<int32_t> parent(count);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<std::pair<uint64_t, int32_t>> edges;
  edges.reserve(3 * count);
  for (int32_t k = 0; k < count; ++k) {
    const auto& f = faces_[order_[first + k]];
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = static_cast<uint32_t>(std::min(f[e], f[(e + 1) % 3]));
      const uint32_t b = static_cast<uint32_t>(std::max(f[e], f[(e + 1) % 3]));
      edges.push_back({(static_cast<uint64_t>(a) << 32) | b, k});
    }
  }
  std::sort(edges.begin(), edges.end());
  int32_t components = count;
  for (size_t k = 1; k < edges.size(); ++k) {
    if (edges[k].first != edges[k - 1].first) continue;
    const int32_t a = find(edges[k].second), b = find(edges[k - 1].second);
    if (a != b) {
      parent[std::max(a, b)] = std::min(a, b);
      --components;
    }
  }
  return components == 1;
}

void NormalConeBvh::Refit(const Vec3d* x0, const Vec3d* x1, const FBox* face_box,
                          const uint8_t* face_active, bool all) {
  face_box_ = face_box;
  face_active_ = face_active;
  if (!nodes_.empty()) RefitNode(0, x0, x1, face_box, face_active, all);
}

void NormalConeBvh::RefitLeaf(Node* n, const Vec3d* x0, const Vec3d* x1, const FBox* face_box,
                              const uint8_t* face_active) const {
  FBox box = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
  Vec3d normals[3 * kLeafSize];
  int count = 0;
  for (int32_t j = n->first; j < n->first + n->count; ++j) {
    const int32_t f = order_[j];
    for (int k = 0; k < 3; ++k) {
      box[k] = std::min(box[k], face_box[f][k]);
      box[k + 3] = std::max(box[k + 3], face_box[f][k + 3]);
    }
    // n(t) = (e1 + t d1) x (e2 + t d2): Bernstein coefficients n0, n0 + m / 2, n1 on [0, 1].
    const auto& t = faces_[f];
    const Vec3d e1 = x0[t[1]] - x0[t[0]], e2 = x0[t[2]] - x0[t[0]];
    const Vec3d g1 = x1[t[1]] - x1[t[0]], g2 = x1[t[2]] - x1[t[0]];
    const Vec3d n0 = Cross(e1, e2);
    const Vec3d m = Cross(e1, g2 - e2) + Cross(g1 - e1, e2);
    normals[count++] = n0;
    normals[count++] = n0 + m * 0.5;
    normals[count++] = Cross(g1, g2);
  }
  n->box = box;
  n->cos_half = ConeOf(normals, count, &n->axis);
  n->safe = cull_ && n->connected && n->cos_half > kSafeCos;
  bool active = false;
  for (int32_t j = n->first; j < n->first + n->count; ++j) active |= face_active[order_[j]] != 0;
  n->active = active;
}

void NormalConeBvh::RefitNode(int32_t i, const Vec3d* x0, const Vec3d* x1, const FBox* face_box,
                              const uint8_t* face_active, bool all) {
  Node& n = nodes_[i];
  if (n.left < 0) {
    bool active = false;
    for (int32_t j = n.first; j < n.first + n.count; ++j) active |= face_active[order_[j]] != 0;
    if (all || active) RefitLeaf(&n, x0, x1, face_box, face_active);
    n.active = active;
    return;
  }
  RefitNode(n.left, x0, x1, face_box, face_active, all);
  RefitNode(n.right, x0, x1, face_box, face_active, all);
  const Node& l = nodes_[n.left];
  const Node& r = nodes_[n.right];
  n.active = l.active | r.active;
  if (!all && !n.active) return;
  for (int k = 0; k < 3; ++k) {
    n.box[k] = std::min(l.box[k], r.box[k]);
    n.box[k + 3] = std::max(l.box[k + 3], r.box[k + 3]);
  }
  n.cos_half = MergedCone(l, r, &n.axis);
  n.safe = cull_ && n.connected && n.cos_half > kSafeCos;
}

float NormalConeBvh::MergedCone(const Node& l, const Node& r, std::array<float, 3>* axis) {
  // The cone around the mean of the two axes.
  const double s[3] = {static_cast<double>(l.axis[0]) + r.axis[0],
                       static_cast<double>(l.axis[1]) + r.axis[1],
                       static_cast<double>(l.axis[2]) + r.axis[2]};
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (!(l.cos_half > 0 && r.cos_half > 0 && len > 1e-6)) return -1;
  const double a[3] = {s[0] / len, s[1] / len, s[2] / len};
  const auto dot = [&](const std::array<float, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  *axis = {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
  return std::min(WidenedCos(dot(l.axis), l.cos_half), WidenedCos(dot(r.axis), r.cos_half));
}

}  // namespace vrg
