#include "knobfusion/backend/point_map_normals.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "knobfusion/shared/raycast.h"

#if defined(__AVX512F__)
#define KF_NORMALS_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself, which -Wuninitialized
// reports wherever those intrinsics are inlined (a known false positive).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#endif

namespace kf {

namespace {

kf_float3 xyz(const Float4& p) {
  return kf_f3(p.x, p.y, p.z);
}

// kf_point_map_normal at pixel x of row y (an interior pixel), zero where a neighbour or the
// pixel itself has no point or the normal is undefined.
Float4 normal_at(const Image<Float4>& points, int x, int y) {
  const Float4 &l = points.at(x - 1, y), &r = points.at(x + 1, y);
  const Float4 &u = points.at(x, y - 1), &d = points.at(x, y + 1);
  if (points.at(x, y).w <= 0 || l.w <= 0 || r.w <= 0 || u.w <= 0 || d.w <= 0) return Float4{};
  kf_float3 n;
  if (!kf_point_map_normal(xyz(l), xyz(r), xyz(u), xyz(d), &n)) return Float4{};
  return Float4{n.x, n.y, n.z, 1.0f};
}

#if KF_NORMALS_AVX512

// 16 consecutive Float4 as x, y, z, w vectors.
struct Points16 {
  __m512 x, y, z, w;
};

Points16 load16(const Float4* p) {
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

void store16(Float4* out, const Points16& v) {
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

// normal_at for pixels x .. x + 15 of row y (all interior): kf_point_map_normal's operations in
// the same order, one pixel per lane, so the same bits.
void normals16(const Image<Float4>& points, int x, int y, Float4* out) {
  const Points16 c = load16(&points.at(x, y));
  const Points16 l = load16(&points.at(x - 1, y)), r = load16(&points.at(x + 1, y));
  const Points16 u = load16(&points.at(x, y - 1)), d = load16(&points.at(x, y + 1));
  const __m512 zero = _mm512_setzero_ps();
  __mmask16 valid = _mm512_cmp_ps_mask(c.w, zero, _CMP_GT_OQ);
  for (const Points16* p : {&l, &r, &u, &d}) valid &= _mm512_cmp_ps_mask(p->w, zero, _CMP_GT_OQ);
  const __m512 dxx = _mm512_sub_ps(r.x, l.x), dxy = _mm512_sub_ps(r.y, l.y);
  const __m512 dxz = _mm512_sub_ps(r.z, l.z);
  const __m512 dyx = _mm512_sub_ps(d.x, u.x), dyy = _mm512_sub_ps(d.y, u.y);
  const __m512 dyz = _mm512_sub_ps(d.z, u.z);
  // kf_cross3(dy, dx).
  const __m512 nx = _mm512_sub_ps(_mm512_mul_ps(dyy, dxz), _mm512_mul_ps(dyz, dxy));
  const __m512 ny = _mm512_sub_ps(_mm512_mul_ps(dyz, dxx), _mm512_mul_ps(dyx, dxz));
  const __m512 nz = _mm512_sub_ps(_mm512_mul_ps(dyx, dxy), _mm512_mul_ps(dyy, dxx));
  const __m512 len = _mm512_sqrt_ps(_mm512_add_ps(
      _mm512_add_ps(_mm512_mul_ps(nx, nx), _mm512_mul_ps(ny, ny)), _mm512_mul_ps(nz, nz)));
  valid &= _mm512_cmp_ps_mask(len, zero, _CMP_GT_OQ);
  const __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), len);
  store16(out,
          {_mm512_maskz_mul_ps(valid, nx, inv), _mm512_maskz_mul_ps(valid, ny, inv),
           _mm512_maskz_mul_ps(valid, nz, inv), _mm512_maskz_mov_ps(valid, _mm512_set1_ps(1.0f))});
}

#endif

}  // namespace

void compute_point_map_normals(RaycastResult& result) {
  const Image<Float4>& points = result.points_W;
  const int w = points.width(), h = points.height();
  // Every pixel is written below (borders zero): no need to clear a buffer of the right size.
  if (result.normals_W.width() != w || result.normals_W.height() != h)
    result.normals_W.resize(w, h, Float4{});
  if (h < 3 || w < 3) {
    std::fill(result.normals_W.data(), result.normals_W.data() + result.normals_W.size(), Float4{});
    return;
  }
  std::fill(&result.normals_W.at(0, 0), &result.normals_W.at(0, 0) + w, Float4{});
  std::fill(&result.normals_W.at(0, h - 1), &result.normals_W.at(0, h - 1) + w, Float4{});
  tbb::parallel_for(tbb::blocked_range<int>(1, h - 1, 16),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int y = rows.begin(); y < rows.end(); ++y) {
                        Float4* out = &result.normals_W.at(0, y);
                        out[0] = out[w - 1] = Float4{};
                        int x = 1;
#if KF_NORMALS_AVX512
                        for (; x + 16 <= w - 1; x += 16) normals16(points, x, y, out + x);
#endif
                        for (; x < w - 1; ++x) out[x] = normal_at(points, x, y);
                      }
                    });
}

}  // namespace kf
