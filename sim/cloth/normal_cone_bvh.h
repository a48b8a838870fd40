// A bounding volume hierarchy over a mesh's triangles with swept normal cones, for self-collision
// culling (Volino & Magnenat-Thalmann 1994; Provot 1997; continuous cones after Tang, Curtis,
// Yoon & Manocha 2009). A connected patch whose normals all stay close to one direction throughout
// a substep is a height field over the plane normal to it and does not collide with itself, so its
// triangle pairs are skipped. Of a garment lying flat, each layer is such a patch, and the pairs
// between layers remain.
//
// Built once from the rest pose: the triangles are grouped by panel side, then split at the median
// of the longest axis of their centroids down to kLeafSize triangles; each node knows whether its
// triangles are edge-connected. Per sweep, Refit takes the triangles' swept boxes and moving
// normals: a triangle's normal n(t) = (b - a) x (c - a) is quadratic in t, so it lies in the cone
// of its three Bernstein coefficients over [0, 1]. Cones are merged conservatively up the tree.
//
// Limit: Volino's theorem allows cones up to 90 degrees if the patch's contour, projected along
// the axis, does not cross itself. This omits the contour test, as most implementations do, and
// asks for 30 degrees instead (kSafeCos). A patch folded in its own plane onto itself without
// turning its normals (a flat spiral) would still be missed; the exact intersection statistic
// counts any such miss.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace vrg {

class NormalConeBvh {
 public:
  using FBox = std::array<float, 6>;  // min x, y, z, max x, y, z (m)
  static constexpr int kLeafSize = 4;
  // A patch is safe when its cone's half angle is below 30 degrees (this is its cosine). Volino's
  // theorem allows up to 90 degrees, but only with the contour test, omitted here: without it, a
  // fan of steep triangles around a crumpled vertex can wrap past 360 degrees in projection and
  // touch itself. Re-detecting a flattening Top unculled found missed contacts in 49 substeps at
  // 60 degrees, 4 at 45, none at 30.
  static constexpr float kSafeCos = 0.866f;

  // `face_group` (one per face, or empty: one group) keeps groups in separate subtrees: a panel
  // side's triangles are split from the other side's first. The arrays must outlive this.
  NormalConeBvh(const std::vector<Vec3d>& rest, const std::vector<std::array<int32_t, 3>>& faces,
                const std::vector<uint8_t>& face_group);

  // Refits every node to the faces' swept boxes `face_box` and their normals moving from x0 to x1;
  // `face_active` marks the faces with a vertex that moved. With `all` false only the nodes over an
  // active face are refitted (the others' faces have not moved since the last refit).
  void Refit(const Vec3d* x0, const Vec3d* x1, const FBox* face_box, const uint8_t* face_active,
             bool all);

  // Calls on_pair(a, b) once for every pair of distinct faces with an active face whose boxes
  // overlap and that no safe patch holds both of. Returns the number of nodes skipped as safe.
  template <typename OnPair>
  int64_t ForEachPair(OnPair&& on_pair) const;

  // Off: no node is safe, every pair whose boxes overlap is visited (from the next refit; tests).
  void SetCulling(bool on) { cull_ = on; }

  // Whether node 0 (the root) is a safe patch: for tests.
  bool RootSafe() const { return !nodes_.empty() && nodes_[0].safe; }

 private:
  struct Node {
    FBox box{};
    std::array<float, 3> axis{};  // the normal cone: unit axis, cos of its half angle
    float cos_half = -1;
    int32_t left = -1, right = -1;  // children; -1 for a leaf
    int32_t first = 0, count = 0;   // its faces: order_[first .. first + count)
    bool connected = false;         // its faces are edge-connected
    bool safe = false;              // connected and its cone narrower than 30 degrees
    bool active = false;            // holds an active face
  };
  int32_t Build(int32_t first, int32_t count, const std::vector<std::array<double, 3>>& centroid,
                const std::vector<uint8_t>& group);
  bool Connected(int32_t first, int32_t count) const;
  void RefitLeaf(Node* n, const Vec3d* x0, const Vec3d* x1, const FBox* face_box,
                 const uint8_t* face_active) const;
  void RefitNode(int32_t i, const Vec3d* x0, const Vec3d* x1, const FBox* face_box,
                 const uint8_t* face_active, bool all);
  template <typename OnPair>
  void Self(int32_t i, OnPair& on_pair, int64_t* skipped) const;
  template <typename OnPair>
  void Between(int32_t a, int32_t b, OnPair& on_pair) const;

  // The cone holding both nodes' cones: the cosine of its half angle (-1: none narrower than
  // 90 degrees) and its axis.
  static float MergedCone(const Node& l, const Node& r, std::array<float, 3>* axis);

  const std::vector<std::array<int32_t, 3>>& faces_;
  std::vector<Node> nodes_;
  std::vector<int32_t> order_;  // faces in leaf order
  bool cull_ = true;
  const FBox* face_box_ = nullptr;        // from the last refit
  const uint8_t* face_active_ = nullptr;  // from the last refit
};

inline bool BoxesOverlap(const NormalConeBvh::FBox& a, const NormalConeBvh::FBox& b) {
  return (a[0] <= b[3]) & (b[0] <= a[3]) & (a[1] <= b[4]) & (b[1] <= a[4]) & (a[2] <= b[5]) &
         (b[2] <= a[5]);
}

template <typename OnPair>
int64_t NormalConeBvh::ForEachPair(OnPair&& on_pair) const {
  int64_t skipped = 0;
  if (!nodes_.empty()) Self(0, on_pair, &skipped);
  return skipped;
}

template <typename OnPair>
void NormalConeBvh::Self(int32_t i, OnPair& on_pair, int64_t* skipped) const {
  const Node& n = nodes_[i];
  if (!n.active) return;
  if (n.safe) {
    ++*skipped;
    return;
  }
  if (n.left < 0) {
    for (int32_t j = n.first; j < n.first + n.count; ++j) {
      for (int32_t k = j + 1; k < n.first + n.count; ++k) {
        const int32_t a = order_[j], b = order_[k];
        if ((face_active_[a] | face_active_[b]) && BoxesOverlap(face_box_[a], face_box_[b])) {
          on_pair(a, b);
        }
      }
    }
    return;
  }
  Self(n.left, on_pair, skipped);
  Self(n.right, on_pair, skipped);
  Between(n.left, n.right, on_pair);
}

template <typename OnPair>
void NormalConeBvh::Between(int32_t a, int32_t b, OnPair& on_pair) const {
  const Node& na = nodes_[a];
  const Node& nb = nodes_[b];
  if (!(na.active | nb.active) || !BoxesOverlap(na.box, nb.box)) return;
  if (na.left < 0 && nb.left < 0) {
    for (int32_t j = na.first; j < na.first + na.count; ++j) {
      const int32_t fa = order_[j];
      for (int32_t k = nb.first; k < nb.first + nb.count; ++k) {
        const int32_t fb = order_[k];
        if ((face_active_[fa] | face_active_[fb]) && BoxesOverlap(face_box_[fa], face_box_[fb])) {
          on_pair(fa, fb);
        }
      }
    }
    return;
  }
  if (nb.left < 0 || (na.left >= 0 && na.count >= nb.count)) {
    Between(na.left, b, on_pair);
    Between(na.right, b, on_pair);
  } else {
    Between(a, nb.left, on_pair);
    Between(a, nb.right, on_pair);
  }
}

}  // namespace vrg
