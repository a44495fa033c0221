// compute_point_map_normals: shared/raycast.h's kf_point_map_normal at every interior pixel,
// a row at a time in Highway lanes (point_normals_lanes-inl.h, the same bits on every
// target) or, for KF_SIMD=scalar and each row's last pixels, through the shared function.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/point_map_normals.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/point_normals_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {

// Pixels 1 .. of interior row y while a whole vector of them is interior; returns the first
// pixel left for the scalar loop.
int NormalsRowLanes(const Float4* up, const Float4* mid, const Float4* down, int width,
                    Float4* out) {
  const DF d;
  const int n = static_cast<int>(hn::Lanes(d));
  const VF zero = hn::Zero(d);
  int x = 1;
  for (; x + n <= width - 1; x += n) {
    const PointLanes c = load_points(mid + x);
    const PointLanes l = load_points(mid + x - 1), r = load_points(mid + x + 1);
    const PointLanes u = load_points(up + x), dn = load_points(down + x);
    // normal_at's `w <= 0` tests, negated: a NaN w passes there as here.
    MF valid = hn::Not(hn::Le(c.w, zero));
    for (const PointLanes* p : {&l, &r, &u, &dn}) valid = hn::AndNot(hn::Le(p->w, zero), valid);
    store_points(point_map_normals(valid, l, r, u, dn), out + x);
  }
  return x;
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "knobfusion/backend/point_map_normals.hpp"
#include "knobfusion/core/simd_target.hpp"
#include "knobfusion/shared/raycast.h"

namespace kf {

HWY_EXPORT(NormalsRowLanes);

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
  const bool scalar = simd_use_scalar();
  tbb::parallel_for(
      tbb::blocked_range<int>(1, h - 1, 16), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          Float4* out = &result.normals_W.at(0, y);
          out[0] = out[w - 1] = Float4{};
          const int x0 =
              scalar ? 1
                     : HWY_DYNAMIC_DISPATCH(NormalsRowLanes)(&points.at(0, y - 1), &points.at(0, y),
                                                             &points.at(0, y + 1), w, out);
          for (int x = x0; x < w - 1; ++x) out[x] = normal_at(points, x, y);
        }
      });
}

}  // namespace kf

#endif  // HWY_ONCE
