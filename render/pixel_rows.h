// Stores of one row of a 4 x 4 ray packet (4 consecutive pixels, SSE2 lanes) into row-major
// images, for the renderer's shading (render/embree_renderer.cc). `cols` is how many of the 4
// pixels lie inside the image (the last packet of a row may stick out); only those are written.
#pragma once

#include <emmintrin.h>
#include <xmmintrin.h>

#include <cstdint>
#include <cstring>

namespace vrg {

// a where mask is set, b elsewhere (SSE2 has no blendv).
inline __m128 Select(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

// Stores the first `cols` lanes of a row.
inline void StoreRow(float* dst, __m128 v, int cols) {
  if (cols == 4) {
    _mm_storeu_ps(dst, v);
    return;
  }
  alignas(16) float tmp[4];
  _mm_store_ps(tmp, v);
  std::memcpy(dst, tmp, sizeof(float) * static_cast<size_t>(cols));
}

// Interleaves three channels of 4 lanes: x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
inline void Interleave3(__m128 x, __m128 y, __m128 z, __m128* a, __m128* b, __m128* c) {
  const __m128 xy01 = _mm_unpacklo_ps(x, y), xy23 = _mm_unpackhi_ps(x, y);  // x0 y0 x1 y1 ...
  *a = _mm_shuffle_ps(xy01, _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0)), _MM_SHUFFLE(2, 0, 1, 0));
  *b = _mm_shuffle_ps(_mm_shuffle_ps(y, z, _MM_SHUFFLE(1, 1, 1, 1)), xy23, _MM_SHUFFLE(1, 0, 2, 0));
  *c = _mm_shuffle_ps(_mm_shuffle_ps(z, x, _MM_SHUFFLE(3, 3, 2, 2)),
                      _mm_shuffle_ps(y, z, _MM_SHUFFLE(3, 3, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
}

// Stores the first `cols` lanes of three channels interleaved (x0 y0 z0 x1 ...).
inline void StoreRow3(float* dst, __m128 x, __m128 y, __m128 z, int cols) {
  __m128 a, b, c;
  Interleave3(x, y, z, &a, &b, &c);
  if (cols == 4) {
    _mm_storeu_ps(dst, a), _mm_storeu_ps(dst + 4, b), _mm_storeu_ps(dst + 8, c);
    return;
  }
  alignas(16) float tmp[12];
  _mm_store_ps(tmp, a), _mm_store_ps(tmp + 4, b), _mm_store_ps(tmp + 8, c);
  std::memcpy(dst, tmp, sizeof(float) * 3 * static_cast<size_t>(cols));
}

// Stores the first `cols` of 4 pixels' `bytes_per_pixel` bytes.
inline void StoreBytes(uint8_t* dst, const uint8_t* src, int bytes_per_pixel, int cols) {
  if (cols == 4) {
    std::memcpy(dst, src, 4 * static_cast<size_t>(bytes_per_pixel));  // constant size: inlined
    return;
  }
  std::memcpy(dst, src, static_cast<size_t>(bytes_per_pixel * cols));
}

// Stores the first `cols` lanes of three channels interleaved, as IEEE half rounded to nearest
// even (as FloatsToHalves): with the CPU's F16C conversion when `f16c`, else FloatToHalf per value
// (the same results).
void StoreHalfRow3F16c(uint16_t* dst, __m128 x, __m128 y, __m128 z, int cols);
void StoreHalfRow3Scalar(uint16_t* dst, __m128 x, __m128 y, __m128 z, int cols);
inline void StoreHalfRow3(uint16_t* dst, __m128 x, __m128 y, __m128 z, int cols, bool f16c) {
  (f16c ? StoreHalfRow3F16c : StoreHalfRow3Scalar)(dst, x, y, z, cols);
}

// Stores 4 pixels' sRGB bytes packed as r | g << 8 | b << 16 (the top byte is ignored).
inline void StorePackedRgbRow(uint8_t* dst, const uint32_t rgb[4], int cols) {
  const uint64_t lo = uint64_t{rgb[0] & 0xFFFFFFu} | uint64_t{rgb[1] & 0xFFFFFFu} << 24 |
                      uint64_t{rgb[2] & 0xFFFFu} << 48;
  const uint32_t hi = (rgb[2] >> 16 & 0xFFu) | (rgb[3] & 0xFFFFFFu) << 8;
  uint8_t bytes[12];
  std::memcpy(bytes, &lo, 8);
  std::memcpy(bytes + 8, &hi, 4);
  if (cols == 4) {
    std::memcpy(dst, bytes, 12);  // constant size: two stores
    return;
  }
  std::memcpy(dst, bytes, 3 * static_cast<size_t>(cols));
}

// Copies `bytes` from src to dst, with non-temporal (streaming) stores for the 64-byte lines of dst
// it covers whole and ordinary ones for a partial line at either end: for images that are written
// once and read only after the frame, so that they neither evict the tracer's working set nor
// read each line in before writing it. Call _mm_sfence() before another thread reads dst.
void StreamBytes(void* dst, const void* src, size_t bytes);

}  // namespace vrg
