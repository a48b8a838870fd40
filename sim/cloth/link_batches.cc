#include "sim/cloth/link_batches.h"

#include <algorithm>
#include <cfloat>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace vrg {

LinkBatchOrder BuildLinkBatchOrder(const std::vector<std::array<int32_t, 2>>& links,
                                   int num_nodes) {
  // Greedy edge colouring: at most 2 * max degree - 1 colours.
  std::vector<int> degree(static_cast<size_t>(num_nodes), 0);
  for (const auto& l : links) {
    ++degree[l[0]];
    ++degree[l[1]];
  }
  const int max_degree = degree.empty() ? 0 : *std::max_element(degree.begin(), degree.end());
  const size_t words = static_cast<size_t>(2 * max_degree) / 64 + 1;
  std::vector<uint64_t> used(static_cast<size_t>(num_nodes) * words, 0);
  std::vector<int> color(links.size());
  int colors = 0;
  for (size_t i = 0; i < links.size(); ++i) {
    const uint64_t* ua = &used[static_cast<size_t>(links[i][0]) * words];
    const uint64_t* ub = &used[static_cast<size_t>(links[i][1]) * words];
    int c = 0;
    for (size_t w = 0; w < words; ++w) {
      const uint64_t free_bits = ~(ua[w] | ub[w]);
      if (free_bits != 0) {
        c = static_cast<int>(w * 64) + __builtin_ctzll(free_bits);
        break;
      }
    }
    color[i] = c;
    colors = std::max(colors, c + 1);
    used[static_cast<size_t>(links[i][0]) * words + c / 64] |= uint64_t{1} << (c % 64);
    used[static_cast<size_t>(links[i][1]) * words + c / 64] |= uint64_t{1} << (c % 64);
  }
  LinkBatchOrder order;
  order.colors = colors;
  for (int c = 0; c < colors; ++c) {
    size_t in_color = 0;
    for (size_t i = 0; i < links.size(); ++i) {
      if (color[i] != c) continue;
      order.link.push_back(static_cast<int32_t>(i));
      ++in_color;
    }
    while (in_color % kLinkLanes != 0) {
      order.link.push_back(-1);
      ++in_color;
    }
  }
  return order;
}

namespace {

#if defined(__SSE2__)
// The lanes in groups of 4: each node stays a (x, y, z, w) vector; only |d|^2 needs the lanes side
// by side (one transpose), and k is broadcast back per lane. w of d is masked to 0, so w never
// changes.
void SolveSse(const LinkLanes& lanes) {
  const size_t n = lanes.c0.size();
  const __m128 zero = _mm_setzero_ps();
  const __m128 eps = _mm_set1_ps(FLT_EPSILON);
  const __m128 xyz = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
  for (size_t i = 0; i < n; i += 4) {
    const __m128 a0 = _mm_loadu_ps(lanes.a[i]), a1 = _mm_loadu_ps(lanes.a[i + 1]);
    const __m128 a2 = _mm_loadu_ps(lanes.a[i + 2]), a3 = _mm_loadu_ps(lanes.a[i + 3]);
    const __m128 b0 = _mm_loadu_ps(lanes.b[i]), b1 = _mm_loadu_ps(lanes.b[i + 1]);
    const __m128 b2 = _mm_loadu_ps(lanes.b[i + 2]), b3 = _mm_loadu_ps(lanes.b[i + 3]);
    const __m128 d0 = _mm_and_ps(_mm_sub_ps(b0, a0), xyz);
    const __m128 d1 = _mm_and_ps(_mm_sub_ps(b1, a1), xyz);
    const __m128 d2 = _mm_and_ps(_mm_sub_ps(b2, a2), xyz);
    const __m128 d3 = _mm_and_ps(_mm_sub_ps(b3, a3), xyz);
    const __m128 s0 = _mm_mul_ps(d0, d0), s1 = _mm_mul_ps(d1, d1);
    const __m128 s2 = _mm_mul_ps(d2, d2), s3 = _mm_mul_ps(d3, d3);
    // Rows of x^2, y^2, z^2 over the 4 lanes.
    const __m128 t0 = _mm_unpacklo_ps(s0, s1), t1 = _mm_unpacklo_ps(s2, s3);
    const __m128 t2 = _mm_unpackhi_ps(s0, s1), t3 = _mm_unpackhi_ps(s2, s3);
    const __m128 len2 =
        _mm_add_ps(_mm_add_ps(_mm_movelh_ps(t0, t1), _mm_movehl_ps(t1, t0)), _mm_movelh_ps(t2, t3));
    const __m128 c0 = _mm_loadu_ps(&lanes.c0[i]), c1 = _mm_loadu_ps(&lanes.c1[i]);
    const __m128 sum = _mm_add_ps(c1, len2);
    const __m128 valid = _mm_and_ps(_mm_cmpgt_ps(c0, zero), _mm_cmpgt_ps(sum, eps));
    const __m128 k = _mm_and_ps(valid, _mm_div_ps(_mm_sub_ps(c1, len2), _mm_mul_ps(c0, sum)));
    const __m128 ka = _mm_mul_ps(k, _mm_loadu_ps(&lanes.ima[i]));
    const __m128 kb = _mm_mul_ps(k, _mm_loadu_ps(&lanes.imb[i]));
    _mm_storeu_ps(lanes.a[i], _mm_sub_ps(a0, _mm_mul_ps(d0, _mm_shuffle_ps(ka, ka, 0x00))));
    _mm_storeu_ps(lanes.a[i + 1], _mm_sub_ps(a1, _mm_mul_ps(d1, _mm_shuffle_ps(ka, ka, 0x55))));
    _mm_storeu_ps(lanes.a[i + 2], _mm_sub_ps(a2, _mm_mul_ps(d2, _mm_shuffle_ps(ka, ka, 0xaa))));
    _mm_storeu_ps(lanes.a[i + 3], _mm_sub_ps(a3, _mm_mul_ps(d3, _mm_shuffle_ps(ka, ka, 0xff))));
    _mm_storeu_ps(lanes.b[i], _mm_add_ps(b0, _mm_mul_ps(d0, _mm_shuffle_ps(kb, kb, 0x00))));
    _mm_storeu_ps(lanes.b[i + 1], _mm_add_ps(b1, _mm_mul_ps(d1, _mm_shuffle_ps(kb, kb, 0x55))));
    _mm_storeu_ps(lanes.b[i + 2], _mm_add_ps(b2, _mm_mul_ps(d2, _mm_shuffle_ps(kb, kb, 0xaa))));
    _mm_storeu_ps(lanes.b[i + 3], _mm_add_ps(b3, _mm_mul_ps(d3, _mm_shuffle_ps(kb, kb, 0xff))));
  }
}

// The same arithmetic on 8 lanes: register j holds lane j in its low half and lane j + 4 in its
// high half, so every 128-bit half computes exactly what SolveSse computes for its 4 lanes.
__attribute__((target("avx"))) inline __m256 Load2(const float* lo, const float* hi) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(lo)), _mm_loadu_ps(hi), 1);
}
__attribute__((target("avx"))) inline void Store2(float* lo, float* hi, __m256 v) {
  _mm_storeu_ps(lo, _mm256_castps256_ps128(v));
  _mm_storeu_ps(hi, _mm256_extractf128_ps(v, 1));
}
__attribute__((target("avx"))) void SolveAvx(const LinkLanes& lanes) {
  const size_t n = lanes.c0.size();
  const __m256 zero = _mm256_setzero_ps();
  const __m256 eps = _mm256_set1_ps(FLT_EPSILON);
  const __m256 xyz = _mm256_castsi256_ps(_mm256_set_epi32(0, -1, -1, -1, 0, -1, -1, -1));
  float* const* pa = lanes.a.data();
  float* const* pb = lanes.b.data();
  for (size_t i = 0; i < n; i += 8) {
    const __m256 a0 = Load2(pa[i], pa[i + 4]), a1 = Load2(pa[i + 1], pa[i + 5]);
    const __m256 a2 = Load2(pa[i + 2], pa[i + 6]), a3 = Load2(pa[i + 3], pa[i + 7]);
    const __m256 b0 = Load2(pb[i], pb[i + 4]), b1 = Load2(pb[i + 1], pb[i + 5]);
    const __m256 b2 = Load2(pb[i + 2], pb[i + 6]), b3 = Load2(pb[i + 3], pb[i + 7]);
    const __m256 d0 = _mm256_and_ps(_mm256_sub_ps(b0, a0), xyz);
    const __m256 d1 = _mm256_and_ps(_mm256_sub_ps(b1, a1), xyz);
    const __m256 d2 = _mm256_and_ps(_mm256_sub_ps(b2, a2), xyz);
    const __m256 d3 = _mm256_and_ps(_mm256_sub_ps(b3, a3), xyz);
    const __m256 s0 = _mm256_mul_ps(d0, d0), s1 = _mm256_mul_ps(d1, d1);
    const __m256 s2 = _mm256_mul_ps(d2, d2), s3 = _mm256_mul_ps(d3, d3);
    const __m256 t0 = _mm256_unpacklo_ps(s0, s1), t1 = _mm256_unpacklo_ps(s2, s3);
    const __m256 t2 = _mm256_unpackhi_ps(s0, s1), t3 = _mm256_unpackhi_ps(s2, s3);
    // movelh(t0, t1) and movehl(t1, t0) per 128-bit half.
    const __m256 x2 = _mm256_shuffle_ps(t0, t1, 0x44), y2 = _mm256_shuffle_ps(t0, t1, 0xee);
    const __m256 z2 = _mm256_shuffle_ps(t2, t3, 0x44);
    const __m256 len2 = _mm256_add_ps(_mm256_add_ps(x2, y2), z2);
    const __m256 c0 = _mm256_loadu_ps(&lanes.c0[i]), c1 = _mm256_loadu_ps(&lanes.c1[i]);
    const __m256 sum = _mm256_add_ps(c1, len2);
    const __m256 valid =
        _mm256_and_ps(_mm256_cmp_ps(c0, zero, _CMP_GT_OQ), _mm256_cmp_ps(sum, eps, _CMP_GT_OQ));
    const __m256 k =
        _mm256_and_ps(valid, _mm256_div_ps(_mm256_sub_ps(c1, len2), _mm256_mul_ps(c0, sum)));
    const __m256 ka = _mm256_mul_ps(k, _mm256_loadu_ps(&lanes.ima[i]));
    const __m256 kb = _mm256_mul_ps(k, _mm256_loadu_ps(&lanes.imb[i]));
    Store2(pa[i], pa[i + 4], _mm256_sub_ps(a0, _mm256_mul_ps(d0, _mm256_shuffle_ps(ka, ka, 0x00))));
    Store2(pa[i + 1], pa[i + 5],
           _mm256_sub_ps(a1, _mm256_mul_ps(d1, _mm256_shuffle_ps(ka, ka, 0x55))));
    Store2(pa[i + 2], pa[i + 6],
           _mm256_sub_ps(a2, _mm256_mul_ps(d2, _mm256_shuffle_ps(ka, ka, 0xaa))));
    Store2(pa[i + 3], pa[i + 7],
           _mm256_sub_ps(a3, _mm256_mul_ps(d3, _mm256_shuffle_ps(ka, ka, 0xff))));
    Store2(pb[i], pb[i + 4], _mm256_add_ps(b0, _mm256_mul_ps(d0, _mm256_shuffle_ps(kb, kb, 0x00))));
    Store2(pb[i + 1], pb[i + 5],
           _mm256_add_ps(b1, _mm256_mul_ps(d1, _mm256_shuffle_ps(kb, kb, 0x55))));
    Store2(pb[i + 2], pb[i + 6],
           _mm256_add_ps(b2, _mm256_mul_ps(d2, _mm256_shuffle_ps(kb, kb, 0xaa))));
    Store2(pb[i + 3], pb[i + 7],
           _mm256_add_ps(b3, _mm256_mul_ps(d3, _mm256_shuffle_ps(kb, kb, 0xff))));
  }
}

// The same arithmetic on 16 lanes: register j holds lanes j, j + 4, j + 8 and j + 12 in its four
// 128-bit quarters, each computing what SolveSse computes for its 4 lanes.
__attribute__((target("avx512f"))) inline __m512 Load4(float* const* p) {
  __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(p[0]));
  v = _mm512_insertf32x4(v, _mm_loadu_ps(p[4]), 1);
  v = _mm512_insertf32x4(v, _mm_loadu_ps(p[8]), 2);
  return _mm512_insertf32x4(v, _mm_loadu_ps(p[12]), 3);
}
__attribute__((target("avx512f"))) inline void Store4(float* const* p, __m512 v) {
  _mm_storeu_ps(p[0], _mm512_castps512_ps128(v));
  _mm_storeu_ps(p[4], _mm512_extractf32x4_ps(v, 1));
  _mm_storeu_ps(p[8], _mm512_extractf32x4_ps(v, 2));
  _mm_storeu_ps(p[12], _mm512_extractf32x4_ps(v, 3));
}
// No fused multiply-adds (AVX-512 implies FMA, and GCC would contract the products and sums).
__attribute__((target("avx512f"), optimize("fp-contract=off"))) void SolveAvx512(
    const LinkLanes& lanes) {
  const size_t n = lanes.c0.size();
  const __m512 zero = _mm512_setzero_ps();
  const __m512 eps = _mm512_set1_ps(FLT_EPSILON);
  const __m512i xyz = _mm512_set4_epi32(0, -1, -1, -1);  // w of d masked to 0
  float* const* pa = lanes.a.data();
  float* const* pb = lanes.b.data();
  for (size_t i = 0; i < n; i += 16) {
    __m512 a[4], b[4], d[4], s[4];
    for (int j = 0; j < 4; ++j) {
      a[j] = Load4(pa + i + j);
      b[j] = Load4(pb + i + j);
      d[j] = _mm512_castsi512_ps(
          _mm512_and_si512(_mm512_castps_si512(_mm512_sub_ps(b[j], a[j])), xyz));
      s[j] = _mm512_mul_ps(d[j], d[j]);
    }
    const __m512 t0 = _mm512_unpacklo_ps(s[0], s[1]), t1 = _mm512_unpacklo_ps(s[2], s[3]);
    const __m512 t2 = _mm512_unpackhi_ps(s[0], s[1]), t3 = _mm512_unpackhi_ps(s[2], s[3]);
    const __m512 x2 = _mm512_shuffle_ps(t0, t1, 0x44), y2 = _mm512_shuffle_ps(t0, t1, 0xee);
    const __m512 z2 = _mm512_shuffle_ps(t2, t3, 0x44);
    const __m512 len2 = _mm512_add_ps(_mm512_add_ps(x2, y2), z2);
    const __m512 c0 = _mm512_loadu_ps(&lanes.c0[i]), c1 = _mm512_loadu_ps(&lanes.c1[i]);
    const __m512 sum = _mm512_add_ps(c1, len2);
    const __mmask16 valid =
        _mm512_cmp_ps_mask(c0, zero, _CMP_GT_OQ) & _mm512_cmp_ps_mask(sum, eps, _CMP_GT_OQ);
    const __m512 k = _mm512_maskz_div_ps(valid, _mm512_sub_ps(c1, len2), _mm512_mul_ps(c0, sum));
    const __m512 ka = _mm512_mul_ps(k, _mm512_loadu_ps(&lanes.ima[i]));
    const __m512 kb = _mm512_mul_ps(k, _mm512_loadu_ps(&lanes.imb[i]));
    const __m512 kas[4] = {_mm512_shuffle_ps(ka, ka, 0x00), _mm512_shuffle_ps(ka, ka, 0x55),
                           _mm512_shuffle_ps(ka, ka, 0xaa), _mm512_shuffle_ps(ka, ka, 0xff)};
    const __m512 kbs[4] = {_mm512_shuffle_ps(kb, kb, 0x00), _mm512_shuffle_ps(kb, kb, 0x55),
                           _mm512_shuffle_ps(kb, kb, 0xaa), _mm512_shuffle_ps(kb, kb, 0xff)};
    for (int j = 0; j < 4; ++j) {
      Store4(pa + i + j, _mm512_sub_ps(a[j], _mm512_mul_ps(d[j], kas[j])));
      Store4(pb + i + j, _mm512_add_ps(b[j], _mm512_mul_ps(d[j], kbs[j])));
    }
  }
}
#endif

}  // namespace

void LinkLanes::Reset(size_t lanes) {
  a.assign(lanes, scratch);
  b.assign(lanes, scratch);
  c0.assign(lanes, 0);
  c1.assign(lanes, 0);
  ima.assign(lanes, 0);
  imb.assign(lanes, 0);
}

void SolveLinkLanes(const LinkLanes& lanes, LinkSimd simd) {
  const size_t n = lanes.c0.size();
#if defined(__SSE2__)
  static const bool has_avx = __builtin_cpu_supports("avx");
  static const bool has_avx512 = __builtin_cpu_supports("avx512f");
  if (simd == LinkSimd::kAvx512 && !has_avx512) simd = LinkSimd::kAvx;
  if (simd == LinkSimd::kAvx && !has_avx) simd = LinkSimd::kSse;
  if (simd == LinkSimd::kAuto) {
    simd = has_avx512 ? LinkSimd::kAvx512 : has_avx ? LinkSimd::kAvx : LinkSimd::kSse;
  }
  if (simd == LinkSimd::kAvx512) {
    SolveAvx512(lanes);
  } else if (simd == LinkSimd::kAvx) {
    SolveAvx(lanes);
  } else if (simd == LinkSimd::kSse) {
    SolveSse(lanes);
  }
  if (simd != LinkSimd::kScalar) return;
#endif
  for (size_t i = 0; i < n; i += kLinkLanes) {
    float k[kLinkLanes], d[kLinkLanes][3];
    for (int l = 0; l < kLinkLanes; ++l) {
      const float* a = lanes.a[i + l];
      const float* b = lanes.b[i + l];
      for (int c = 0; c < 3; ++c) d[l][c] = b[c] - a[c];
      const float len2 = (d[l][0] * d[l][0] + d[l][1] * d[l][1]) + d[l][2] * d[l][2];
      const float c0 = lanes.c0[i + l], c1 = lanes.c1[i + l], sum = c1 + len2;
      k[l] = c0 > 0 && sum > FLT_EPSILON ? (c1 - len2) / (c0 * sum) : 0.0f;
    }
    for (int l = 0; l < kLinkLanes; ++l) {
      float* a = lanes.a[i + l];
      float* b = lanes.b[i + l];
      const float ka = k[l] * lanes.ima[i + l], kb = k[l] * lanes.imb[i + l];
      for (int c = 0; c < 3; ++c) {
        a[c] -= d[l][c] * ka;
        b[c] += d[l][c] * kb;
      }
    }
  }
}

}  // namespace vrg
