// The depth and model pyramids. The halved depth, the normals of each level and the halved
// model maps run a row at a time in Highway lanes (any lane count, the target chosen at run time),
// each lane doing the scalar loop's float operations in the same order, so every target gives the
// scalar loops' bits (tests/unit/cpu_backend/test_pyramid_parity.cpp); KF_SIMD=scalar and each
// row's last pixels run the scalar loops.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/tracking/depth_pyramid.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/point_normals_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {

// downsample_depth's pixels of an output row from 0 on while a whole vector fits (top / bottom:
// the input rows 2y, 2y + 1), one per lane with the scalar loop's operations. Returns the first
// pixel left for the scalar loop.
int DownsampleDepthRowLanes(const float* top, const float* bottom, float max_spread_m,
                            int out_width, float* out) {
  const DF d;
  const int n = static_cast<int>(hn::Lanes(d));
  const VF zero = hn::Zero(d), one = hn::Set(d, 1.0f), spread = hn::Set(d, max_spread_m);
  int x = 0;
  for (; x + n <= out_width; x += n) {
    const VF t0 = hn::LoadU(d, top + 2 * x), t1 = hn::LoadU(d, top + 2 * x + n);
    const VF b0 = hn::LoadU(d, bottom + 2 * x), b1 = hn::LoadU(d, bottom + 2 * x + n);
    // top[2x], top[2x + 1], bottom[2x], bottom[2x + 1].
    const VF v[4] = {hn::ConcatEven(d, t1, t0), hn::ConcatOdd(d, t1, t0), hn::ConcatEven(d, b1, b0),
                     hn::ConcatOdd(d, b1, b0)};
    VF lo = hn::Set(d, 1e30f);
    for (const VF& s : v)  // if (d > 0) lo = std::min(lo, d), i.e. d < lo ? d : lo
      lo = hn::IfThenElse(hn::And(hn::Gt(s, zero), hn::Lt(s, lo)), s, lo);
    VF sum = zero, count = zero;  // count: small whole numbers, exact in float
    for (const VF& s : v) {
      const MF take = hn::And(hn::Gt(s, zero), hn::Le(hn::Sub(s, lo), spread));
      sum = hn::IfThenElse(take, hn::Add(sum, s), sum);
      count = hn::IfThenElse(take, hn::Add(count, one), count);
    }
    hn::StoreU(hn::IfThenElseZero(hn::Gt(count, zero), hn::Div(sum, count)), d, out + x);
  }
  return x;
}

// depth_normals' pixels of an interior row (up / mid / down: the depth rows y - 1, y, y + 1;
// ray_y3: their ray_y) from 1 on while a whole vector is interior, one pixel per lane with the
// scalar loop's operations. Returns the first pixel left for the scalar loop.
int DepthNormalsRowLanes(const float* up, const float* mid, const float* down, const float* ray_x,
                         const float* ray_y3, int width, Float4* out) {
  const DF d;
  const int n = static_cast<int>(hn::Lanes(d));
  const VF zero = hn::Zero(d);
  const VF ry_u = hn::Set(d, ray_y3[0]), ry_m = hn::Set(d, ray_y3[1]), ry_d = hn::Set(d, ray_y3[2]);
  int x = 1;
  for (; x + n <= width - 1; x += n) {
    const VF dl = hn::LoadU(d, mid + x - 1), dm = hn::LoadU(d, mid + x);
    const VF dr = hn::LoadU(d, mid + x + 1), du = hn::LoadU(d, up + x);
    const VF dd = hn::LoadU(d, down + x);
    // `<= 0` as the scalar test: a NaN depth is not a hole there either.
    MF hole = hn::Le(dm, zero);
    for (const VF& v : {dl, dr, du, dd}) hole = hn::Or(hole, hn::Le(v, zero));
    const VF rx_l = hn::LoadU(d, ray_x + x - 1), rx_m = hn::LoadU(d, ray_x + x);
    const VF rx_r = hn::LoadU(d, ray_x + x + 1);
    // point(x, y, d) = (ray_x[x] d, ray_y[y] d, d).
    const PointLanes l{hn::Mul(rx_l, dl), hn::Mul(ry_m, dl), dl, zero};
    const PointLanes r{hn::Mul(rx_r, dr), hn::Mul(ry_m, dr), dr, zero};
    const PointLanes u{hn::Mul(rx_m, du), hn::Mul(ry_u, du), du, zero};
    const PointLanes dn{hn::Mul(rx_m, dd), hn::Mul(ry_d, dd), dd, zero};
    store_points(point_map_normals(hn::Not(hole), l, r, u, dn), out + x);
  }
  return x;
}

// downsample_with_holes' pixels of an output row from 0 on while a whole vector fits, one per
// lane with the scalar loop's operations (top / bottom: the input rows 2y, 2y + 1). Returns the
// first pixel left for the scalar loop.
int DownsampleWithHolesRowLanes(const Float4* top, const Float4* bottom, bool renormalize,
                                int out_width, Float4* out) {
  const DF d;
  const int n = static_cast<int>(hn::Lanes(d));
  const VF zero = hn::Zero(d), four = hn::Set(d, 4.0f);
  // The even and the odd ones of 2n consecutive Float4s.
  const auto load_pairs = [&](const Float4* p, PointLanes& even, PointLanes& odd) {
    const PointLanes a = load_points(p), b = load_points(p + n);
    even = {hn::ConcatEven(d, b.x, a.x), hn::ConcatEven(d, b.y, a.y), hn::ConcatEven(d, b.z, a.z),
            hn::ConcatEven(d, b.w, a.w)};
    odd = {hn::ConcatOdd(d, b.x, a.x), hn::ConcatOdd(d, b.y, a.y), hn::ConcatOdd(d, b.z, a.z),
           hn::ConcatOdd(d, b.w, a.w)};
  };
  int x = 0;
  for (; x + n <= out_width; x += n) {
    PointLanes s[4];  // top[2x], top[2x + 1], bottom[2x], bottom[2x + 1]
    load_pairs(top + 2 * x, s[0], s[1]);
    load_pairs(bottom + 2 * x, s[2], s[3]);
    MF hole = hn::Le(s[0].w, zero);
    for (int k = 1; k < 4; ++k) hole = hn::Or(hole, hn::Le(s[k].w, zero));
    const auto mean = [&](VF PointLanes::*c) {
      return hn::Div(hn::Add(hn::Add(hn::Add(s[0].*c, s[1].*c), s[2].*c), s[3].*c), four);
    };
    PointLanes m{mean(&PointLanes::x), mean(&PointLanes::y), mean(&PointLanes::z),
                 hn::Set(d, 1.0f)};
    if (renormalize) {
      const VF len = length3(Vec3{{m.x, m.y, m.z}});
      hole = hn::Or(hole, hn::Le(len, zero));
      m.x = hn::Div(m.x, len);
      m.y = hn::Div(m.y, len);
      m.z = hn::Div(m.z, len);
    }
    const MF keep = hn::Not(hole);
    store_points({hn::IfThenElseZero(keep, m.x), hn::IfThenElseZero(keep, m.y),
                  hn::IfThenElseZero(keep, m.z), hn::IfThenElseZero(keep, m.w)},
                 out + x);
  }
  return x;
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "knobfusion/core/simd_target.hpp"
#include "knobfusion/shared/raycast.h"
#include "knobfusion/tracking/depth_pyramid.hpp"

namespace kf {

HWY_EXPORT(DownsampleDepthRowLanes);
HWY_EXPORT(DepthNormalsRowLanes);
HWY_EXPORT(DownsampleWithHolesRowLanes);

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

}  // namespace

void downsample_depth(const DepthImage& depth_m, DepthImage& out, float max_spread_m) {
  ensure_size(out, depth_m.width() / 2, depth_m.height() / 2);
  const bool scalar = simd_use_scalar();
  tbb::parallel_for(
      rows_of(0, out.height(), out.width()), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          const float* top = &depth_m.at(0, 2 * y);
          const float* bottom = &depth_m.at(0, 2 * y + 1);
          float* row = &out.at(0, y);
          const int x0 = scalar ? 0
                                : HWY_DYNAMIC_DISPATCH(DownsampleDepthRowLanes)(
                                      top, bottom, max_spread_m, out.width(), row);
          for (int x = x0; x < out.width(); ++x) {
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
            row[x] = n > 0 ? sum / static_cast<float>(n) : 0.f;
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
  const bool scalar = simd_use_scalar();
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
      const float ray_y3[3] = {ray_y[y - 1], ray_y[y], ray_y[y + 1]};
      const int x0 = scalar ? 1
                            : HWY_DYNAMIC_DISPATCH(DepthNormalsRowLanes)(
                                  up, mid, down, ray_x.data(), ray_y3, w, row);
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
  const bool scalar = simd_use_scalar();
  tbb::parallel_for(
      rows_of(0, out.height(), out.width()), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          const Float4* top = &map.at(0, 2 * y);
          const Float4* bottom = &map.at(0, 2 * y + 1);
          Float4* row = &out.at(0, y);
          const int x0 = scalar ? 0
                                : HWY_DYNAMIC_DISPATCH(DownsampleWithHolesRowLanes)(
                                      top, bottom, renormalize, out.width(), row);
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

#endif  // HWY_ONCE
