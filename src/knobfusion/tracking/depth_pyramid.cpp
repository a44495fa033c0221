#include "knobfusion/tracking/depth_pyramid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "knobfusion/shared/raycast.h"

#if defined(__AVX512F__)
#define KF_PYRAMID_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself, which -Wuninitialized
// reports wherever those intrinsics are inlined (a known false positive).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "knobfusion/backend/point_normals_avx512.hpp"
#endif

namespace kf {

namespace {

// Rows in tasks of at least ~8k pixels (the coarse levels are too small to split).
tbb::blocked_range<int> rows_of(int begin, int end, int width) {
  return tbb::blocked_range<int>(begin, std::max(begin, end),
                                 static_cast<std::size_t>(std::max(1, 8192 / std::max(width, 1))));
}

template <class T>
void ensure_size(Image<T>& image, int width, int height) {
  if (image.width() != width || image.height() != height) image.resize(width, height, T{});
}

#if KF_PYRAMID_AVX512
// depth_normals' pixels x .. x + 15 of an interior row (up / mid / down: the depth rows y - 1,
// y, y + 1; ray_y: its three rows' ray_y), one pixel per lane with the scalar loop's operations.
void depth_normals16(const float* up, const float* mid, const float* down, const float* ray_x,
                     const float ray_y[3], int x, Float4* out) {
  const __m512 zero = _mm512_setzero_ps();
  const __m512 dl = _mm512_loadu_ps(mid + x - 1), dm = _mm512_loadu_ps(mid + x);
  const __m512 dr = _mm512_loadu_ps(mid + x + 1), du = _mm512_loadu_ps(up + x);
  const __m512 dd = _mm512_loadu_ps(down + x);
  __mmask16 hole = 0;  // `<= 0` as the scalar test: a NaN depth is not a hole there either
  for (__m512 v : {dm, dl, dr, du, dd}) hole |= _mm512_cmp_ps_mask(v, zero, _CMP_LE_OQ);
  const __m512 rx_l = _mm512_loadu_ps(ray_x + x - 1), rx_m = _mm512_loadu_ps(ray_x + x);
  const __m512 rx_r = _mm512_loadu_ps(ray_x + x + 1);
  const __m512 ry_u = _mm512_set1_ps(ray_y[0]), ry_m = _mm512_set1_ps(ray_y[1]);
  const __m512 ry_d = _mm512_set1_ps(ray_y[2]);
  // point(x, y, d) = (ray_x[x] d, ray_y[y] d, d).
  const avx512::Points16 l{_mm512_mul_ps(rx_l, dl), _mm512_mul_ps(ry_m, dl), dl, zero};
  const avx512::Points16 r{_mm512_mul_ps(rx_r, dr), _mm512_mul_ps(ry_m, dr), dr, zero};
  const avx512::Points16 u{_mm512_mul_ps(rx_m, du), _mm512_mul_ps(ry_u, du), du, zero};
  const avx512::Points16 d{_mm512_mul_ps(rx_m, dd), _mm512_mul_ps(ry_d, dd), dd, zero};
  avx512::store16(out + x, avx512::point_map_normals(static_cast<__mmask16>(~hole), l, r, u, d));
}

// The even and the odd ones of 32 consecutive Float4s.
void load_pairs(const Float4* p, avx512::Points16& even, avx512::Points16& odd) {
  const avx512::Points16 a = avx512::load16(p), b = avx512::load16(p + 16);
  const __m512i e = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i o = _mm512_add_epi32(e, _mm512_set1_epi32(1));
  even = {_mm512_permutex2var_ps(a.x, e, b.x), _mm512_permutex2var_ps(a.y, e, b.y),
          _mm512_permutex2var_ps(a.z, e, b.z), _mm512_permutex2var_ps(a.w, e, b.w)};
  odd = {_mm512_permutex2var_ps(a.x, o, b.x), _mm512_permutex2var_ps(a.y, o, b.y),
         _mm512_permutex2var_ps(a.z, o, b.z), _mm512_permutex2var_ps(a.w, o, b.w)};
}

// downsample_with_holes' pixels x .. x + 15 of an output row, one per lane with the scalar
// loop's operations.
void downsample_with_holes16(const Float4* top, const Float4* bottom, bool renormalize, int x,
                             Float4* out) {
  avx512::Points16 s[4];
  load_pairs(top + 2 * x, s[0], s[1]);
  load_pairs(bottom + 2 * x, s[2], s[3]);
  const __m512 zero = _mm512_setzero_ps(), four = _mm512_set1_ps(4.0f);
  __mmask16 hole = 0;
  for (const avx512::Points16& c : s) hole |= _mm512_cmp_ps_mask(c.w, zero, _CMP_LE_OQ);
  auto mean = [&](__m512 avx512::Points16::*c) {
    return _mm512_div_ps(
        _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(s[0].*c, s[1].*c), s[2].*c), s[3].*c), four);
  };
  avx512::Points16 m{mean(&avx512::Points16::x), mean(&avx512::Points16::y),
                     mean(&avx512::Points16::z), _mm512_set1_ps(1.0f)};
  if (renormalize) {
    const __m512 len = _mm512_sqrt_ps(_mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(m.x, m.x), _mm512_mul_ps(m.y, m.y)), _mm512_mul_ps(m.z, m.z)));
    hole |= _mm512_cmp_ps_mask(len, zero, _CMP_LE_OQ);
    m.x = _mm512_div_ps(m.x, len);
    m.y = _mm512_div_ps(m.y, len);
    m.z = _mm512_div_ps(m.z, len);
  }
  const __mmask16 keep = static_cast<__mmask16>(~hole);
  avx512::store16(out + x, {_mm512_maskz_mov_ps(keep, m.x), _mm512_maskz_mov_ps(keep, m.y),
                            _mm512_maskz_mov_ps(keep, m.z), _mm512_maskz_mov_ps(keep, m.w)});
}
#endif

}  // namespace

void downsample_depth(const DepthImage& depth_m, DepthImage& out, float max_spread_m) {
  ensure_size(out, depth_m.width() / 2, depth_m.height() / 2);
  tbb::parallel_for(
      rows_of(0, out.height(), out.width()), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          const float* top = &depth_m.at(0, 2 * y);
          const float* bottom = &depth_m.at(0, 2 * y + 1);
          for (int x = 0; x < out.width(); ++x) {
            const float v[4] = {top[2 * x], top[2 * x + 1], bottom[2 * x], bottom[2 * x + 1]};
            float lo = 1e30f;
            for (float d : v)
              if (d > 0) lo = std::min(lo, d);
            float sum = 0;
            int n = 0;
            for (float d : v)
              if (d > 0 && d - lo <= max_spread_m) {
                sum += d;
                ++n;
              }
            out.at(x, y) = n > 0 ? sum / static_cast<float>(n) : 0.f;
          }
        }
      });
}

DepthImage downsample_depth(const DepthImage& depth_m, float max_spread_m) {
  DepthImage out;
  downsample_depth(depth_m, out, max_spread_m);
  return out;
}

void depth_normals(const DepthImage& depth_m, const PinholeIntrinsics& K, Image<Float4>& out) {
  const int w = depth_m.width(), h = depth_m.height();
  ensure_size(out, w, h);
  // kf_backproject's divisions, once per column and row: p = (rx * d, ry * d, d).
  std::vector<float> ray_x(static_cast<std::size_t>(w)), ray_y(static_cast<std::size_t>(h));
  for (int x = 0; x < w; ++x) ray_x[x] = (static_cast<float>(x) - K.cx) / K.fx;
  for (int y = 0; y < h; ++y) ray_y[y] = (static_cast<float>(y) - K.cy) / K.fy;
  auto point = [&](int x, int y, float d) { return kf_f3(ray_x[x] * d, ray_y[y] * d, d); };
  tbb::parallel_for(rows_of(0, h, w), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      Float4* row = &out.at(0, y);
      if (y == 0 || y == h - 1) {  // the border has no 4-neighbourhood
        std::fill(row, row + w, Float4{});
        continue;
      }
      const float* up = &depth_m.at(0, y - 1);
      const float* mid = &depth_m.at(0, y);
      const float* down = &depth_m.at(0, y + 1);
      row[0] = Float4{};
      row[w - 1] = Float4{};
      int x0 = 1;
#if KF_PYRAMID_AVX512
      const float ray_y3[3] = {ray_y[y - 1], ray_y[y], ray_y[y + 1]};
      for (; x0 + 16 <= w - 1; x0 += 16)
        depth_normals16(up, mid, down, ray_x.data(), ray_y3, x0, row);
#endif
      for (int x = x0; x < w - 1; ++x) {
        row[x] = Float4{};
        if (mid[x] <= 0 || mid[x - 1] <= 0 || mid[x + 1] <= 0 || up[x] <= 0 || down[x] <= 0)
          continue;
        kf_float3 n;
        if (kf_point_map_normal(point(x - 1, y, mid[x - 1]), point(x + 1, y, mid[x + 1]),
                                point(x, y - 1, up[x]), point(x, y + 1, down[x]), &n))
          row[x] = Float4{n.x, n.y, n.z, 1.f};
      }
    }
  });
}

Image<Float4> depth_normals(const DepthImage& depth_m, const PinholeIntrinsics& K) {
  Image<Float4> out;
  depth_normals(depth_m, K, out);
  return out;
}

void build_depth_pyramid(const DepthImage& depth_m, const PinholeIntrinsics& K, int num_levels,
                         DepthPyramid& out) {
  out.levels.resize(static_cast<std::size_t>(num_levels));
  out.levels[0].depth_m = depth_m;
  out.levels[0].K = K;
  for (int l = 1; l < num_levels; ++l) {
    downsample_depth(out.levels[l - 1].depth_m, out.levels[l].depth_m);
    out.levels[l].K = out.levels[l - 1].K.downsampled(2);
  }
  for (PyramidLevel& level : out.levels) depth_normals(level.depth_m, level.K, level.normals_C);
}

void downsample_with_holes(const Image<Float4>& map, bool renormalize, Image<Float4>& out) {
  ensure_size(out, map.width() / 2, map.height() / 2);
  tbb::parallel_for(
      rows_of(0, out.height(), out.width()), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          const Float4* top = &map.at(0, 2 * y);
          const Float4* bottom = &map.at(0, 2 * y + 1);
          Float4* row = &out.at(0, y);
          int x0 = 0;
#if KF_PYRAMID_AVX512
          for (; x0 + 16 <= out.width(); x0 += 16)
            downsample_with_holes16(top, bottom, renormalize, x0, row);
#endif
          for (int x = x0; x < out.width(); ++x) {
            row[x] = Float4{};
            const Float4 s[4] = {top[2 * x], top[2 * x + 1], bottom[2 * x], bottom[2 * x + 1]};
            if (s[0].w <= 0 || s[1].w <= 0 || s[2].w <= 0 || s[3].w <= 0) continue;
            Float4 m{(s[0].x + s[1].x + s[2].x + s[3].x) / 4,
                     (s[0].y + s[1].y + s[2].y + s[3].y) / 4,
                     (s[0].z + s[1].z + s[2].z + s[3].z) / 4, 1.f};
            if (renormalize) {
              const float len = std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z);
              if (len <= 0) continue;
              m.x /= len;
              m.y /= len;
              m.z /= len;
            }
            row[x] = m;
          }
        }
      });
}

Image<Float4> downsample_with_holes(const Image<Float4>& map, bool renormalize) {
  Image<Float4> out;
  downsample_with_holes(map, renormalize, out);
  return out;
}

}  // namespace kf
