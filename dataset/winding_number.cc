#include "dataset/winding_number.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace vrg {

WindingNumber::WindingNumber(std::vector<Vec3d> vertices, std::vector<std::array<int32_t, 3>> faces,
                             double beta)
    : v_(std::move(vertices)), f_(std::move(faces)), beta_(beta) {
  const int32_t n = static_cast<int32_t>(f_.size());
  order_.resize(n);
  centroid_.resize(n);
  area_normal_.resize(n);
  for (int32_t t = 0; t < n; ++t) {
    order_[t] = t;
    const Vec3d& a = v_[f_[t][0]];
    const Vec3d& b = v_[f_[t][1]];
    const Vec3d& c = v_[f_[t][2]];
    centroid_[t] = (a + b + c) / 3.0;
    area_normal_[t] = Cross(b - a, c - a) * 0.5;
  }
  if (n > 0) {
    nodes_.reserve(2 * n / 4 + 1);
    Build(0, n);
  }
}

int32_t WindingNumber::Build(int32_t begin, int32_t end) {
  const int32_t id = static_cast<int32_t>(nodes_.size());
  nodes_.push_back(Node());
  Node node;
  double area = 0;
  Vec3d center(0, 0, 0), dipole(0, 0, 0);
  Box3d box, cbox;
  for (int32_t i = begin; i < end; ++i) {
    const int32_t t = order_[i];
    const double a = Norm(area_normal_[t]);
    area += a;
    center += centroid_[t] * a;
    dipole += area_normal_[t];
    for (int k = 0; k < 3; ++k) box.Extend(v_[f_[t][k]]);
    cbox.Extend(centroid_[t]);
  }
  node.center = area > 0 ? center / area : box.Center();
  node.dipole = dipole;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3d q((corner & 1) ? box.max.x : box.min.x, (corner & 2) ? box.max.y : box.min.y,
                  (corner & 4) ? box.max.z : box.min.z);
    node.radius = std::max(node.radius, Norm(q - node.center));
  }
  if (end - begin <= 8) {
    node.begin = begin;
    node.end = end;
  } else {
    const Vec3d size = cbox.Size();
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
    const int32_t mid = (begin + end) / 2;
    auto coord = [&](int32_t t) {
      return axis == 0 ? centroid_[t].x : axis == 1 ? centroid_[t].y : centroid_[t].z;
    };
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int32_t a, int32_t b) {
                       return coord(a) < coord(b) || (coord(a) == coord(b) && a < b);
                     });
    node.left = Build(begin, mid);
    node.right = Build(mid, end);
  }
  nodes_[id] = node;
  return id;
}

double WindingNumber::TriangleSolidAngle(int32_t t, const Vec3d& p) const {
  // Van Oosterom and Strackee 1983.
  const Vec3d a = v_[f_[t][0]] - p, b = v_[f_[t][1]] - p, c = v_[f_[t][2]] - p;
  const double la = Norm(a), lb = Norm(b), lc = Norm(c);
  const double num = Dot(a, Cross(b, c));
  const double den = la * lb * lc + Dot(a, b) * lc + Dot(b, c) * la + Dot(c, a) * lb;
  return 2 * std::atan2(num, den);
}

double WindingNumber::Exact(const Vec3d& p) const {
  double sum = 0;
  for (int32_t t = 0; t < static_cast<int32_t>(f_.size()); ++t) sum += TriangleSolidAngle(t, p);
  return sum / (4 * M_PI);
}

double WindingNumber::At(const Vec3d& p) const {
  if (nodes_.empty()) return 0;
  double sum = 0;
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    const Vec3d d = n.center - p;
    const double dist = Norm(d);
    if (dist > beta_ * n.radius) {
      sum += Dot(n.dipole, d) / (dist * dist * dist);  // far: the cluster as a dipole
    } else if (n.left < 0) {
      for (int32_t i = n.begin; i < n.end; ++i) sum += TriangleSolidAngle(order_[i], p);
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return sum / (4 * M_PI);
}

std::vector<float> WindingNumberGrid(const WindingNumber& w, int n) {
  std::vector<float> out(static_cast<size_t>(n) * n * n);
  const double step = n > 1 ? 1.0 / (n - 1) : 0;
  tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          out[(static_cast<size_t>(i) * n + j) * n + k] =
              static_cast<float>(w.At({i * step, j * step, k * step}));
        }
      }
    }
  });
  return out;
}

}  // namespace vrg
