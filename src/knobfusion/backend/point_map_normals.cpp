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
#include "knobfusion/backend/point_normals_avx512.hpp"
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

// normal_at for pixels x .. x + 15 of row y (all interior): kf_point_map_normal's operations in
// the same order, one pixel per lane, so the same bits.
void normals16(const Image<Float4>& points, int x, int y, Float4* out) {
  using avx512::load16;
  using avx512::Points16;
  const Points16 c = load16(&points.at(x, y));
  const Points16 l = load16(&points.at(x - 1, y)), r = load16(&points.at(x + 1, y));
  const Points16 u = load16(&points.at(x, y - 1)), d = load16(&points.at(x, y + 1));
  const __m512 zero = _mm512_setzero_ps();
  __mmask16 valid = _mm512_cmp_ps_mask(c.w, zero, _CMP_GT_OQ);
  for (const Points16* p : {&l, &r, &u, &d}) valid &= _mm512_cmp_ps_mask(p->w, zero, _CMP_GT_OQ);
  avx512::store16(out, avx512::point_map_normals(valid, l, r, u, d));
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
