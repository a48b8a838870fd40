// Distance links laid out for a SIMD Gauss-Seidel sweep (the position solve that Bullet's
// btSoftBody::PSolve_Links does one link at a time). Links are greedily edge-coloured so that no
// two links of a colour share a node; each colour is cut into batches of 16 lanes, so the 16
// links of a batch can be solved at once (AVX-512), as two halves of 8 (AVX) or as four quarters
// of 4 (SSE) and their results stored in any order: all give the same bits. Bullet-free: the sweep
// works on pointers to (x, y, z, w) floats, which may be Bullet's own node positions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vrg {

constexpr int kLinkLanes = 16;

// Lane l of batch k is entry kLinkLanes * k + l; an entry of -1 is padding (no link).
struct LinkBatchOrder {
  std::vector<int32_t> link;  // index into the `links` given to BuildLinkBatchOrder
  int colors = 0;
};

// `links` are node index pairs in [0, num_nodes), in the order that ties are broken in (each link
// takes the lowest colour free at both of its nodes; a colour's links keep their given order).
LinkBatchOrder BuildLinkBatchOrder(const std::vector<std::array<int32_t, 2>>& links, int num_nodes);

// The lanes of a sweep, structure of arrays, one entry per lane (a multiple of kLinkLanes).
// a[i], b[i] point at the x, y, z, w floats of a link's two nodes; w is never changed. Padding
// lanes point at scratch floats and have c0 = 0.
struct LinkLanes {
  LinkLanes() = default;
  LinkLanes(const LinkLanes&) = delete;  // padding lanes point into `scratch`
  LinkLanes& operator=(const LinkLanes&) = delete;
  // `lanes` lanes, all padding (pointing at `scratch`, c0 = 0) until filled in.
  void Reset(size_t lanes);

  std::vector<float*> a, b;
  std::vector<float> c0;        // (inverse mass a + inverse mass b) / stiffness, as Bullet's m_c0
  std::vector<float> c1;        // rest length squared (m^2), as Bullet's m_c1
  std::vector<float> ima, imb;  // inverse masses (1/kg); 0 pins a node
  alignas(16) float scratch[4] = {0, 0, 0, 0};
};

// One Gauss-Seidel sweep over the batches in order, with Bullet's update per link:
//   d = b - a, k = (c1 - |d|^2) / (c0 (c1 + |d|^2)), a -= d k ima, b += d k imb,
// skipped where c0 <= 0 or c1 + |d|^2 <= FLT_EPSILON, with |d|^2 summed as (x^2 + y^2) + z^2 and
// no fused multiply-adds.
// kAuto takes AVX-512 where the CPU has it, else AVX, else SSE; every choice gives bit-identical
// positions.
enum class LinkSimd { kAuto, kAvx512, kAvx, kSse, kScalar };
void SolveLinkLanes(const LinkLanes& lanes, LinkSimd simd = LinkSimd::kAuto);

}  // namespace vrg
