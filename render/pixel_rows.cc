#include "render/pixel_rows.h"

#include <immintrin.h>

#include <algorithm>
#include <cstring>

#include "zarr/zarr_store.h"

namespace vrg {

__attribute__((target("avx,f16c"))) void StoreHalfRow3F16c(uint16_t* dst, __m128 x, __m128 y,
                                                           __m128 z, int cols) {
  __m128 a, b, c;
  Interleave3(x, y, z, &a, &b, &c);
  constexpr int kRound = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const __m128i ab = _mm256_cvtps_ph(_mm256_insertf128_ps(_mm256_castps128_ps256(a), b, 1), kRound);
  const __m128i ch = _mm_cvtps_ph(c, kRound);
  if (cols == 4) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), ab);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + 8), ch);
    return;
  }
  alignas(16) uint16_t tmp[16];
  _mm_store_si128(reinterpret_cast<__m128i*>(tmp), ab);
  _mm_storel_epi64(reinterpret_cast<__m128i*>(tmp + 8), ch);
  std::memcpy(dst, tmp, sizeof(uint16_t) * 3 * static_cast<size_t>(cols));
}

void StoreHalfRow3Scalar(uint16_t* dst, __m128 x, __m128 y, __m128 z, int cols) {
  __m128 v[3];
  Interleave3(x, y, z, &v[0], &v[1], &v[2]);
  alignas(16) float tmp[12];
  for (int i = 0; i < 3; ++i) _mm_store_ps(tmp + 4 * i, v[i]);
  for (int i = 0; i < 3 * cols; ++i) dst[i] = FloatToHalf(tmp[i]);
}

void StreamBytes(void* dst_v, const void* src_v, size_t bytes) {
  auto* dst = static_cast<uint8_t*>(dst_v);
  const auto* src = static_cast<const uint8_t*>(src_v);
  size_t head = std::min(bytes, (64 - (reinterpret_cast<uintptr_t>(dst) & 63)) & 63);
  bytes -= head;
  // A partial line at either end (rows of images whose width is no multiple of 64 pixels, or a
  // tile's last, narrower row) in 16-byte pieces as far as they go: a memcpy call per piece cost
  // more than the copy.
  for (; head >= 16; head -= 16, dst += 16, src += 16) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(src)));
  }
  std::memcpy(dst, src, head);
  dst += head, src += head;
  for (; bytes >= 64; bytes -= 64, dst += 64, src += 64) {
    for (int k = 0; k < 4; ++k) {
      _mm_stream_si128(reinterpret_cast<__m128i*>(dst) + k,
                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(src) + k));
    }
  }
  for (; bytes >= 16; bytes -= 16, dst += 16, src += 16) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(src)));
  }
  std::memcpy(dst, src, bytes);
}

}  // namespace vrg
