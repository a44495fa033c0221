// The band segments of a row (band_segments.hpp): Highway lanes for every SIMD target, chosen
// at run time, and the scalar definition they equal bit for bit.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/map/band_segments.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/core/lane_ops-inl.h"
#include "knobfusion/map/band_segments.hpp"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// (R_W_C x + t_W_C) / block, row by row as band_segment: ((r0 x + r1 y) + r2 z) + t.
HWY_INLINE Vec3 to_block_units(const BandGeometry& g, const Vec3& p) {
  const DF d;
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const VF row = hn::Add(hn::Add(hn::Mul(hn::Set(d, g.R_W_C[3 * i]), p.v[0]),
                                   hn::Mul(hn::Set(d, g.R_W_C[3 * i + 1]), p.v[1])),
                           hn::Mul(hn::Set(d, g.R_W_C[3 * i + 2]), p.v[2]));
    out.v[i] = hn::Mul(hn::Add(row, hn::Set(d, g.t_W_C[i])), hn::Set(d, g.inv_block_m));
  }
  return out;
}

void BandSegmentsRowLanes(const BandGeometry& g, const float* ray_x, float ray_y,
                          const float* depth_row_m, int width, BandRow& out) {
  const DF d;
  const DI di;
  const int n = static_cast<int>(hn::Lanes(d));
  const VF zero = hn::Zero(d), mu = hn::Set(d, g.mu_m), ry = hn::Set(d, ray_y);
  // The row's last, partial vector is read from copies padded with holes (depth 0).
  alignas(HWY_MAX_BYTES) float tail_d[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_ray[HWY_MAX_BYTES / sizeof(float)];
  out.count = 0;
  for (int x0 = 0; x0 < width; x0 += n) {
    const float* dp = row_or_padded_tail(depth_row_m, x0, width, tail_d);
    const float* rp = row_or_padded_tail(ray_x, x0, width, tail_ray);
    const VF depth = hn::LoadU(d, dp);
    const MF valid = hn::Gt(depth, zero);
    if (hn::AllFalse(d, valid)) continue;
    const Vec3 p{{hn::Mul(hn::LoadU(d, rp), depth), hn::Mul(ry, depth), depth}};
    // Eigen's normalized(): p / sqrt(|p|^2) where |p|^2 > 0, else p.
    const VF n2 =
        hn::Add(hn::Add(hn::Mul(p.v[0], p.v[0]), hn::Mul(p.v[1], p.v[1])), hn::Mul(p.v[2], p.v[2]));
    const MF positive = hn::Gt(n2, zero);
    const VF len = hn::Sqrt(n2);
    Vec3 lo, hi;
    for (int i = 0; i < 3; ++i) {
      const VF band = hn::Mul(hn::IfThenElse(positive, hn::Div(p.v[i], len), p.v[i]), mu);
      lo.v[i] = hn::Sub(p.v[i], band);
      hi.v[i] = hn::Add(p.v[i], band);
    }
    const Vec3 a = to_block_units(g, lo), b = to_block_units(g, hi);
    const Compressor<> compact(valid);
    MF single = valid;
    const int k = out.count;
    for (int i = 0; i < 3; ++i) {
      const VI cell_a = hn::ConvertTo(di, hn::Floor(a.v[i]));
      const VI cell_b = hn::ConvertTo(di, hn::Floor(b.v[i]));
      single = hn::And(single, to_f(hn::Eq(cell_a, cell_b)));
      compact.store(a.v[i], d, out.a[i].data() + k);
      compact.store(b.v[i], d, out.b[i].data() + k);
      compact.store(cell_a, di, out.cell[i].data() + k);
    }
    out.count += static_cast<int>(
        compact.store(hn::VecFromMask(di, to_i(single)), di, out.single.data() + k));
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include <cmath>

#include "knobfusion/core/simd_target.hpp"

namespace kf {

HWY_EXPORT(BandSegmentsRowLanes);

void band_segment(const BandGeometry& g, const float p_C[3], float a[3], float b[3]) {
  const float n2 = p_C[0] * p_C[0] + p_C[1] * p_C[1] + p_C[2] * p_C[2];
  const float len = std::sqrt(n2);
  float lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    const float band = (n2 > 0.f ? p_C[i] / len : p_C[i]) * g.mu_m;
    lo[i] = p_C[i] - band;
    hi[i] = p_C[i] + band;
  }
  for (int i = 0; i < 3; ++i) {
    const float* r = g.R_W_C + 3 * i;
    a[i] = (r[0] * lo[0] + r[1] * lo[1] + r[2] * lo[2] + g.t_W_C[i]) * g.inv_block_m;
    b[i] = (r[0] * hi[0] + r[1] * hi[1] + r[2] * hi[2] + g.t_W_C[i]) * g.inv_block_m;
  }
}

namespace {

void band_segments_row_scalar(const BandGeometry& g, const float* ray_x, float ray_y,
                              const float* depth_row_m, int width, BandRow& out) {
  out.count = 0;
  for (int x = 0; x < width; ++x) {
    const float d = depth_row_m[x];
    if (!(d > 0.f)) continue;
    const float p_C[3] = {ray_x[x] * d, ray_y * d, d};
    float a[3], b[3];
    band_segment(g, p_C, a, b);
    const int k = out.count++;
    bool single = true;
    for (int i = 0; i < 3; ++i) {
      out.a[i][k] = a[i];
      out.b[i][k] = b[i];
      out.cell[i][k] = static_cast<std::int32_t>(std::floor(a[i]));
      single = single && out.cell[i][k] == static_cast<std::int32_t>(std::floor(b[i]));
    }
    out.single[k] = single ? -1 : 0;
  }
}

}  // namespace

void band_segments_row(const BandGeometry& g, const float* ray_x, float ray_y,
                       const float* depth_row_m, int width, BandRow& out) {
  const std::size_t room = static_cast<std::size_t>(width) + BandRow::kSlack;
  if (out.single.size() < room) {
    for (int i = 0; i < 3; ++i) {
      out.a[i].resize(room);
      out.b[i].resize(room);
      out.cell[i].resize(room);
    }
    out.single.resize(room);
  }
  if (simd_use_scalar())
    band_segments_row_scalar(g, ray_x, ray_y, depth_row_m, width, out);
  else
    HWY_DYNAMIC_DISPATCH(BandSegmentsRowLanes)(g, ray_x, ray_y, depth_row_m, width, out);
}

}  // namespace kf

#endif  // HWY_ONCE
