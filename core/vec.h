// Small fixed-size vector and box types. Units are carried by names and comments (metres unless
// stated). Kept dependency-free so that every module can use them; heavy linear algebra belongs in
// the modules that need it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vrg {

template <typename T>
struct Vec2 {
  T x = 0, y = 0;
  constexpr Vec2() = default;
  constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
  Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(T s) const { return {x * s, y * s}; }
  Vec2 operator/(T s) const { return {x / s, y / s}; }
  bool operator==(const Vec2& o) const { return x == o.x && y == o.y; }
};

template <typename T>
struct Vec3 {
  T x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  const T& operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3 operator*(T s) const { return {x * s, y * s, z * s}; }
  Vec3 operator/(T s) const { return {x / s, y / s, z / s}; }
  Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const Vec3& o) const { return !(*this == o); }
};

using Vec2d = Vec2<double>;
using Vec3d = Vec3<double>;
using Vec3f = Vec3<float>;

template <typename T>
T Dot(const Vec2<T>& a, const Vec2<T>& b) {
  return a.x * b.x + a.y * b.y;
}
// z of the 3-D cross product: > 0 when b is counter-clockwise from a.
template <typename T>
T Cross(const Vec2<T>& a, const Vec2<T>& b) {
  return a.x * b.y - a.y * b.x;
}
template <typename T>
T Norm(const Vec2<T>& a) {
  return std::sqrt(Dot(a, a));
}
template <typename T>
T Dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
Vec3<T> Cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
T Norm(const Vec3<T>& a) {
  return std::sqrt(Dot(a, a));
}
template <typename T>
Vec3<T> Normalized(const Vec3<T>& a) {
  const T n = Norm(a);
  return n > 0 ? a / n : a;
}
inline Vec3d ToDouble(const Vec3f& v) { return {v.x, v.y, v.z}; }
inline Vec3f ToFloat(const Vec3d& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

// Distance from p to the segment [a, b].
inline double PointSegmentDistance(const Vec2d& p, const Vec2d& a, const Vec2d& b) {
  const Vec2d ab = b - a;
  const double len2 = Dot(ab, ab);
  double t = len2 > 0 ? Dot(p - a, ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Norm(p - (a + ab * t));
}

// Axis-aligned box [min, max]; empty until a point is added.
struct Box3d {
  Vec3d min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
  Vec3d max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity()};

  Box3d() = default;
  Box3d(const Vec3d& lo, const Vec3d& hi) : min(lo), max(hi) {}
  bool Empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
  void Extend(const Vec3d& p) {
    for (int i = 0; i < 3; ++i) {
      min[i] = std::min(min[i], p[i]);
      max[i] = std::max(max[i], p[i]);
    }
  }
  void Extend(const Box3d& b) {
    if (b.Empty()) return;
    Extend(b.min);
    Extend(b.max);
  }
  Vec3d Center() const { return (min + max) * 0.5; }
  Vec3d Size() const { return max - min; }
  double MaxEdge() const {
    const Vec3d s = Size();
    return std::max({s.x, s.y, s.z});
  }
  bool Contains(const Vec3d& p, double tolerance = 0) const {
    for (int i = 0; i < 3; ++i) {
      if (p[i] < min[i] - tolerance || p[i] > max[i] + tolerance) return false;
    }
    return true;
  }
  bool Contains(const Box3d& b, double tolerance = 0) const {
    return Contains(b.min, tolerance) && Contains(b.max, tolerance);
  }
};

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection 5.1.5), and
// its barycentric weights (wa, wb, wc) in `w` if not null.
inline Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                                    Vec3d* w = nullptr) {
  auto out = [&](double wa, double wb, double wc) {
    if (w) *w = {wa, wb, wc};
    return a * wa + b * wb + c * wc;
  };
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return out(1, 0, 0);
  const Vec3d bp = p - b;
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return out(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return out(1 - v, v, 0);
  }
  const Vec3d cp = p - c;
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return out(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double v = d2 / (d2 - d6);
    return out(1 - v, 0, v);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return out(0, 1 - v, v);
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, u = vc * denom;
  return out(1 - v - u, v, u);
}

// The integer cell of `p` on a grid of `cell` spacing (floor), packed 21 bits per axis into one
// key (coordinates wrap every 2^21 cells: far beyond any scene here). Spatial hashes and voxel
// counts use this one definition.
inline uint64_t CellKey(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x & 0x1fffff) << 42) | (static_cast<uint64_t>(y & 0x1fffff) << 21) |
         static_cast<uint64_t>(z & 0x1fffff);
}
// floor(v) as an integer cell index; beyond +-1e15 (and NaN, which counts as negative) clamped,
// since converting those to int64 is undefined.
inline int64_t CellIndex(double v) {
  if (!(v > -1e15 && v < 1e15))
    return v > 0 ? int64_t{1000000000000000} : -int64_t{1000000000000000};
  return static_cast<int64_t>(std::floor(v));
}
template <typename T>
uint64_t CellKeyOf(const Vec3<T>& p, double cell) {
  return CellKey(CellIndex(p.x / cell), CellIndex(p.y / cell), CellIndex(p.z / cell));
}

}  // namespace vrg
