#include "sim/cloth/box_scan.h"

#include <immintrin.h>

#include <cstring>

namespace vrg {
namespace {

struct CompressTable {
  alignas(8) uint8_t index[256][8];
  CompressTable() {
    for (int m = 0; m < 256; ++m) {
      int k = 0;
      for (int i = 0; i < 8; ++i)
        if (m & (1 << i)) index[m][k++] = static_cast<uint8_t>(i);
      while (k < 8) index[m][k++] = 0;
    }
  }
};
const CompressTable kCompress;

// Writes the ids of the lanes set in `m` (the first `left` lanes count) to hits + count.
__attribute__((target("avx2"))) inline int Compress(int m, uint32_t left, const int32_t* ids,
                                                    int32_t* hits) {
  if (left < 8) m &= (1 << left) - 1;
  uint64_t packed;
  std::memcpy(&packed, kCompress.index[m], 8);
  const __m256i perm = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<int64_t>(packed)));
  const __m256i f =
      _mm256_permutevar8x32_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(ids)), perm);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(hits), f);
  return __builtin_popcount(m);
}

}  // namespace

bool CpuHasAvx2() { return __builtin_cpu_supports("avx2"); }

int ScanPointScalar(const BoxArrays& box, const int32_t* ids, uint32_t begin, uint32_t end,
                    float px, float py, float pz, int32_t* hits) {
  const float *x0 = box[0].data(), *y0 = box[1].data(), *z0 = box[2].data();
  const float *x1 = box[3].data(), *y1 = box[4].data(), *z1 = box[5].data();
  int count = 0;
  for (uint32_t e = begin; e < end; ++e) {
    const bool inside = (px >= x0[e]) & (py >= y0[e]) & (pz >= z0[e]) & (px <= x1[e]) &
                        (py <= y1[e]) & (pz <= z1[e]);
    hits[count] = ids[e];
    count += inside;
  }
  return count;
}

__attribute__((target("avx2"))) int ScanPointAvx2(const BoxArrays& box, const int32_t* ids,
                                                  uint32_t begin, uint32_t end, float px, float py,
                                                  float pz, int32_t* hits) {
  const __m256 vx = _mm256_set1_ps(px), vy = _mm256_set1_ps(py), vz = _mm256_set1_ps(pz);
  const float *x0 = box[0].data(), *y0 = box[1].data(), *z0 = box[2].data();
  const float *x1 = box[3].data(), *y1 = box[4].data(), *z1 = box[5].data();
  int count = 0;
  for (uint32_t e = begin; e < end; e += 8) {
    __m256 in = _mm256_and_ps(_mm256_cmp_ps(_mm256_loadu_ps(x0 + e), vx, _CMP_LE_OQ),
                              _mm256_cmp_ps(_mm256_loadu_ps(y0 + e), vy, _CMP_LE_OQ));
    in = _mm256_and_ps(in, _mm256_cmp_ps(_mm256_loadu_ps(z0 + e), vz, _CMP_LE_OQ));
    in = _mm256_and_ps(in, _mm256_cmp_ps(_mm256_loadu_ps(x1 + e), vx, _CMP_GE_OQ));
    in = _mm256_and_ps(in, _mm256_cmp_ps(_mm256_loadu_ps(y1 + e), vy, _CMP_GE_OQ));
    in = _mm256_and_ps(in, _mm256_cmp_ps(_mm256_loadu_ps(z1 + e), vz, _CMP_GE_OQ));
    count += Compress(_mm256_movemask_ps(in), end - e, ids + e, hits + count);
  }
  return count;
}

}  // namespace vrg
