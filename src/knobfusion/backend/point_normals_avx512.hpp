#pragma once
// kf_point_map_normal (shared/raycast.h) for 16 pixels per AVX-512 step, with its float
// operations in the same order (so the same bits), and the Float4 <-> components shuffles
// around it. Include only where __AVX512F__ is defined, from code compiled without
// floating-point contraction (as the shared/ math is).
#include <immintrin.h>

#include "knobfusion/core/image.hpp"

namespace kf::avx512 {

// 16 points (or normals), one per lane, as components.
struct Points16 {
  __m512 x, y, z, w;
};

// 16 consecutive Float4s.
inline Points16 load16(const Float4* p) {
  const float* f = &p->x;
  const __m512 a0 = _mm512_loadu_ps(f), a1 = _mm512_loadu_ps(f + 16);
  const __m512 a2 = _mm512_loadu_ps(f + 32), a3 = _mm512_loadu_ps(f + 48);
  // xy: x of 8 points, then their y; zw likewise.
  const __m512i xy = _mm512_set_epi32(29, 25, 21, 17, 13, 9, 5, 1, 28, 24, 20, 16, 12, 8, 4, 0);
  const __m512i zw = _mm512_set_epi32(31, 27, 23, 19, 15, 11, 7, 3, 30, 26, 22, 18, 14, 10, 6, 2);
  const __m512 xy0 = _mm512_permutex2var_ps(a0, xy, a1), xy1 = _mm512_permutex2var_ps(a2, xy, a3);
  const __m512 zw0 = _mm512_permutex2var_ps(a0, zw, a1), zw1 = _mm512_permutex2var_ps(a2, zw, a3);
  return {_mm512_shuffle_f32x4(xy0, xy1, 0x44), _mm512_shuffle_f32x4(xy0, xy1, 0xee),
          _mm512_shuffle_f32x4(zw0, zw1, 0x44), _mm512_shuffle_f32x4(zw0, zw1, 0xee)};
}

// Writes 16 consecutive Float4s.
inline void store16(Float4* out, const Points16& v) {
  const __m512i lo = _mm512_set_epi32(23, 7, 22, 6, 21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
  const __m512i hi = _mm512_add_epi32(lo, _mm512_set1_epi32(8));
  // Pairs (x, y) and (z, w) of points 0-7 and 8-15, then the pairs interleaved.
  const __m512d xy0 = _mm512_castps_pd(_mm512_permutex2var_ps(v.x, lo, v.y));
  const __m512d xy1 = _mm512_castps_pd(_mm512_permutex2var_ps(v.x, hi, v.y));
  const __m512d zw0 = _mm512_castps_pd(_mm512_permutex2var_ps(v.z, lo, v.w));
  const __m512d zw1 = _mm512_castps_pd(_mm512_permutex2var_ps(v.z, hi, v.w));
  const __m512i first = _mm512_set_epi64(11, 3, 10, 2, 9, 1, 8, 0);
  const __m512i second = _mm512_set_epi64(15, 7, 14, 6, 13, 5, 12, 4);
  double* d = reinterpret_cast<double*>(&out->x);
  _mm512_storeu_pd(d, _mm512_permutex2var_pd(xy0, first, zw0));
  _mm512_storeu_pd(d + 8, _mm512_permutex2var_pd(xy0, second, zw0));
  _mm512_storeu_pd(d + 16, _mm512_permutex2var_pd(xy1, first, zw1));
  _mm512_storeu_pd(d + 24, _mm512_permutex2var_pd(xy1, second, zw1));
}

// kf_point_map_normal(left, right, up, down) in each lane of `valid` (w of the points is not
// read): (n, 1) where it returns 1, zero where it returns 0 and outside `valid`.
inline Points16 point_map_normals(__mmask16 valid, const Points16& l, const Points16& r,
                                  const Points16& u, const Points16& d) {
  const __m512 dxx = _mm512_sub_ps(r.x, l.x), dxy = _mm512_sub_ps(r.y, l.y);
  const __m512 dxz = _mm512_sub_ps(r.z, l.z);
  const __m512 dyx = _mm512_sub_ps(d.x, u.x), dyy = _mm512_sub_ps(d.y, u.y);
  const __m512 dyz = _mm512_sub_ps(d.z, u.z);
  // kf_cross3(dy, dx), kf_length3, kf_scale3(n, 1 / len).
  const __m512 nx = _mm512_sub_ps(_mm512_mul_ps(dyy, dxz), _mm512_mul_ps(dyz, dxy));
  const __m512 ny = _mm512_sub_ps(_mm512_mul_ps(dyz, dxx), _mm512_mul_ps(dyx, dxz));
  const __m512 nz = _mm512_sub_ps(_mm512_mul_ps(dyx, dxy), _mm512_mul_ps(dyy, dxx));
  const __m512 len = _mm512_sqrt_ps(_mm512_add_ps(
      _mm512_add_ps(_mm512_mul_ps(nx, nx), _mm512_mul_ps(ny, ny)), _mm512_mul_ps(nz, nz)));
  valid &= _mm512_cmp_ps_mask(len, _mm512_setzero_ps(), _CMP_GT_OQ);
  const __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), len);
  return {_mm512_maskz_mul_ps(valid, nx, inv), _mm512_maskz_mul_ps(valid, ny, inv),
          _mm512_maskz_mul_ps(valid, nz, inv), _mm512_maskz_mov_ps(valid, _mm512_set1_ps(1.0f))};
}

}  // namespace kf::avx512
