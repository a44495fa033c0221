// The photometric terms of a row (cpu_photometric_terms.hpp): shared/photometric.h's
// kf_photometric_term in Highway lanes (explicit Mul then Add, no fused multiply-add, exact Div,
// the scalar's comparisons with their NaN outcomes), or pixel by pixel through the function.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_photometric_terms.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/cpu/cpu_photometric_terms.hpp"
#include "knobfusion/core/lane_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

namespace {

// The four corners of each lane's 2x2 footprint (indices valid: inactive lanes read index 0).
struct Footprint {
  VI a, b, c, d;
  VF ax, ay;
};

HWY_INLINE Footprint footprint(MF keep, int width, VF u, VF v) {
  const DF df;
  const DI di;
  const VI x0 = hn::ConvertTo(di, hn::Floor(u)), y0 = hn::ConvertTo(di, hn::Floor(v));
  const VI w = hn::Set(di, width), one = hn::Set(di, 1);
  const VI a = hn::IfThenElseZero(to_i(keep), hn::Add(x0, hn::Mul(y0, w)));
  const VI c = hn::Add(a, w);
  return {a,
          hn::Add(a, one),
          c,
          hn::Add(c, one),
          hn::Sub(u, hn::ConvertTo(df, x0)),
          hn::Sub(v, hn::ConvertTo(df, y0))};
}

// An image's values at the four corners of each lane's footprint.
struct Corners {
  VF a, b, c, d;
};

// Corners a, b (and c, d) are neighbours in memory: one 64-bit gather per lane fetches both, half
// the gathered elements of four float gathers, then the pairs are split into even and odd floats.
HWY_INLINE void gather_pairs(const float* image, VI index, VF& left, VF& right) {
  const DF d;
  const hn::Half<DI> dh;
  const hn::Repartition<int64_t, DF> d64;    // a lane per pair: half as many as floats
  const VI bytes = hn::ShiftLeft<2>(index);  // float index to byte offset
  const auto lower = hn::GatherOffset(d64, reinterpret_cast<const int64_t*>(image),
                                      hn::PromoteTo(d64, hn::LowerHalf(dh, bytes)));
  const auto upper = hn::GatherOffset(d64, reinterpret_cast<const int64_t*>(image),
                                      hn::PromoteTo(d64, hn::UpperHalf(dh, bytes)));
  left = hn::ConcatEven(d, hn::BitCast(d, upper), hn::BitCast(d, lower));
  right = hn::ConcatOdd(d, hn::BitCast(d, upper), hn::BitCast(d, lower));
}

HWY_INLINE Corners gather_corners(const float* image, const Footprint& f) {
  Corners out;
  gather_pairs(image, f.a, out.a, out.b);
  gather_pairs(image, f.c, out.c, out.d);
  return out;
}

// kf_bilinear_scalar: (1 - ay) ((1 - ax) a + ax b) + ay ((1 - ax) c + ax d).
HWY_INLINE VF bilinear(const Corners& v, const Footprint& f) {
  const DF d;
  const VF one = hn::Set(d, 1.0f);
  const VF bx = hn::Sub(one, f.ax), by = hn::Sub(one, f.ay);
  const VF top = hn::Add(hn::Mul(bx, v.a), hn::Mul(f.ax, v.b));
  const VF bottom = hn::Add(hn::Mul(bx, v.c), hn::Mul(f.ax, v.d));
  return hn::Add(hn::Mul(by, top), hn::Mul(f.ay, bottom));
}

// Row r of R^T v for the rotation of T: (m[r] x + m[4 + r] y) + m[8 + r] z.
HWY_INLINE VF transposed_row(const kf_pose& T, int r, const Vec3& v) {
  const DF d;
  return hn::Add(pose_row_xy(hn::Set(d, T.m[r]), hn::Set(d, T.m[4 + r]), v.v[0], v.v[1]),
                 hn::Mul(hn::Set(d, T.m[8 + r]), v.v[2]));
}

}  // namespace

void GatherPhotometricRowLanes(const PhotometricTermInputs& in, int y, PhotometricPoints& out) {
  const DF d;
  const DI di;
  const int n = static_cast<int>(hn::Lanes(d));
  const int width = in.width;
  const float* d_row = in.depth + static_cast<std::size_t>(y) * width;
  const float* i_row = in.intensity + static_cast<std::size_t>(y) * width;
  const std::size_t base = static_cast<std::size_t>(y) * out.stride;
  const VF zero = hn::Zero(d);
  const VF ray_y = hn::Set(d, (static_cast<float>(y) - in.K.cy) / in.K.fy);
  alignas(HWY_MAX_BYTES) float tail_d[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_i[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_ray[HWY_MAX_BYTES / sizeof(float)];
  int count = 0;
  for (int x0 = 0; x0 < width; x0 += n) {
    const VF depth = hn::LoadU(d, row_or_padded_tail(d_row, x0, width, tail_d));
    const VF intensity_C = hn::LoadU(d, row_or_padded_tail(i_row, x0, width, tail_i));
    // !(d > 0): no reading; !(I_C >= 0): no (selected) intensity.
    const MF keep = hn::And(hn::Gt(depth, zero), hn::Ge(intensity_C, zero));
    if (hn::AllFalse(d, keep)) continue;
    const VF ray = hn::LoadU(d, row_or_padded_tail(in.ray_x, x0, width, tail_ray));
    const Compressor<> compact(keep);
    const std::size_t k = base + static_cast<std::size_t>(count);
    compact.store(hn::Iota(di, x0), di, out.x.data() + k);
    compact.store(hn::Mul(ray, depth), d, out.p_C[0].data() + k);  // kf_backproject
    compact.store(hn::Mul(ray_y, depth), d, out.p_C[1].data() + k);
    compact.store(depth, d, out.p_C[2].data() + k);
    count += static_cast<int>(compact.store(intensity_C, d, out.intensity.data() + k));
  }
  out.count[static_cast<std::size_t>(y)] = count;
}

void PhotometricRowLanes(const PhotometricTermInputs& in, const PhotometricPoints& points, int y,
                         IcpRowTerms& out) {
  const DF d;
  const DI di;
  const int n = static_cast<int>(hn::Lanes(d));
  const int count = points.count[static_cast<std::size_t>(y)];
  const std::size_t base = static_cast<std::size_t>(y) * points.stride;
  const VF zero = hn::Zero(d);
  const VF max_u = hn::Set(d, static_cast<float>(in.K_V.width - 2));
  const VF max_v = hn::Set(d, static_cast<float>(in.K_V.height - 2));
  const VF min_gradient_sq = hn::Set(d, in.params.min_gradient_sq);
  const VF max_abs_residual = hn::Set(d, in.params.max_abs_residual);
  const bool huber_on = in.params.huber_delta > 0.0f;  // kf_huber_weight: delta <= 0 is off
  const VF huber_delta = hn::Set(d, in.params.huber_delta);
  const VF fx = hn::Set(d, in.K_V.fx), fy = hn::Set(d, in.K_V.fy), one = hn::Set(d, 1.0f);
  out.count = 0;
  // The rows' arrays have room for a whole vector after their points: the lanes past `count`
  // load padding and are masked off.
  for (int k0 = 0; k0 < count; k0 += n) {
    const std::size_t at = base + static_cast<std::size_t>(k0);
    MF keep = hn::FirstN(d, static_cast<std::size_t>(count - k0));
    const Vec3 p_C{{hn::LoadU(d, points.p_C[0].data() + at),
                    hn::LoadU(d, points.p_C[1].data() + at),
                    hn::LoadU(d, points.p_C[2].data() + at)}};
    const VF intensity_C = hn::LoadU(d, points.intensity.data() + at);
    const Vec3 p_V = pose_apply(in.T_V_W, pose_apply(in.T_W_C, p_C));
    keep = hn::AndNot(hn::Le(p_V.v[2], zero), keep);  // kf_project: z <= 0 fails
    const auto [u, v] = project(LaneIntrinsics(in.K_V), p_V);
    keep = hn::And(keep, hn::And(hn::And(hn::Ge(u, zero), hn::Ge(v, zero)),
                                 hn::And(hn::Le(u, max_u), hn::Le(v, max_v))));
    if (hn::AllFalse(d, keep)) continue;
    const Footprint f = footprint(keep, in.K_V.width, u, v);
    // kf_sample_intensity: any corner < 0 has no intensity.
    const Corners intensity_corners = gather_corners(in.intensity_V, f);
    for (const VF& corner :
         {intensity_corners.a, intensity_corners.b, intensity_corners.c, intensity_corners.d})
      keep = hn::AndNot(hn::Lt(corner, zero), keep);
    if (hn::AllFalse(d, keep)) continue;
    const VF intensity_V = bilinear(intensity_corners, f);
    const VF gx = bilinear(gather_corners(in.grad_x_V, f), f);
    const VF gy = bilinear(gather_corners(in.grad_y_V, f), f);
    keep = hn::AndNot(hn::Lt(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), min_gradient_sq), keep);
    VF r = hn::Sub(intensity_V, intensity_C);
    keep = hn::AndNot(hn::Gt(hn::Abs(r), max_abs_residual), keep);
    if (hn::AllFalse(d, keep)) continue;
    const VF inv_z = hn::Div(one, p_V.v[2]);
    const VF gfx = hn::Mul(gx, fx), gfy = hn::Mul(gy, fy);
    const Vec3 g{
        {hn::Mul(gfx, inv_z), hn::Mul(gfy, inv_z),
         hn::Mul(hn::Mul(hn::Neg(hn::Add(hn::Mul(gfx, p_V.v[0]), hn::Mul(gfy, p_V.v[1]))), inv_z),
                 inv_z)}};
    const Vec3 g_W{{transposed_row(in.T_V_W, 0, g), transposed_row(in.T_V_W, 1, g),
                    transposed_row(in.T_V_W, 2, g)}};
    const Vec3 a{{transposed_row(in.T_W_C, 0, g_W), transposed_row(in.T_W_C, 1, g_W),
                  transposed_row(in.T_W_C, 2, g_W)}};
    // kf_point_update_jacobian: J = [a, p_C x a].
    VF J[6] = {a.v[0],
               a.v[1],
               a.v[2],
               hn::Sub(hn::Mul(p_C.v[1], a.v[2]), hn::Mul(p_C.v[2], a.v[1])),
               hn::Sub(hn::Mul(p_C.v[2], a.v[0]), hn::Mul(p_C.v[0], a.v[2])),
               hn::Sub(hn::Mul(p_C.v[0], a.v[1]), hn::Mul(p_C.v[1], a.v[0]))};
    if (huber_on) fold_weight(huber_weight(r, huber_delta), J, r);  // kf_photometric_term's
    const Compressor<> compact(keep);
    const int k = out.count;
    compact.store(hn::LoadU(di, points.x.data() + at), di, out.x.data() + k);
    for (int i = 0; i < 6; ++i) compact.store(J[i], d, out.J[i].data() + k);
    compact.store(r, d, out.r.data() + k);
    out.count += static_cast<int>(compact.store(one, d, out.w.data() + k));
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "knobfusion/backend/photometric_equations.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/simd_target.hpp"

namespace kf {

HWY_EXPORT(GatherPhotometricRowLanes);
HWY_EXPORT(PhotometricRowLanes);

PhotometricTermContext::PhotometricTermContext(const PhotometricLevelData& level, const Pose& T_W_C,
                                               const kf_photometric_params& params,
                                               PhotometricPoints* cache)
    : ray_x_(static_cast<std::size_t>(level.K.width)) {
  check_photometric_level(level);
  in_.depth = level.depth_m->data();
  in_.intensity = level.intensity->data();
  in_.intensity_V = level.intensity_V->data();
  in_.grad_x_V = level.grad_x_V->data();
  in_.grad_y_V = level.grad_y_V->data();
  in_.width = level.K.width;
  in_.T_W_C = to_kf_pose(T_W_C);
  in_.T_V_W = to_kf_pose(level.T_W_V.inverse());
  in_.K = to_kf_intrinsics(level.K);
  in_.K_V = to_kf_intrinsics(level.K_V);
  in_.params = params;
  for (std::size_t x = 0; x < ray_x_.size(); ++x)
    ray_x_[x] = (static_cast<float>(x) - in_.K.cx) / in_.K.fx;
  in_.ray_x = ray_x_.data();
  PhotometricPoints& points = cache != nullptr ? *cache : own_points_;
  points_ = &points;
  const int height = level.K.height;
  if (level.data_version != 0 && points.data_version == level.data_version &&
      points.stride == in_.width + kIcpTermPadding &&
      points.count.size() == static_cast<std::size_t>(height))
    return;
  points.stride = in_.width + kIcpTermPadding;
  points.count.assign(static_cast<std::size_t>(height), 0);
  const std::size_t size = static_cast<std::size_t>(height) * points.stride;
  // resize, not assign: the padding lanes are loaded but masked off, whatever they hold.
  points.x.resize(size);
  for (auto& c : points.p_C) c.resize(size);
  points.intensity.resize(size);
  tbb::parallel_for(tbb::blocked_range<int>(0, height, icp_row_grain(in_.width)),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int y = rows.begin(); y < rows.end(); ++y)
                        HWY_DYNAMIC_DISPATCH(GatherPhotometricRowLanes)(in_, y, points);
                    });
  points.data_version = level.data_version;
}

void PhotometricTermContext::row_terms_scalar(int y, IcpRowTerms& out) const {
  out.reserve(in_.width);
  out.count = 0;
  const std::size_t row = static_cast<std::size_t>(y) * in_.width;
  for (int x = 0; x < in_.width; ++x) {
    const float z = in_.depth[row + x], intensity_C = in_.intensity[row + x];
    if (!(z > 0.f) || !(intensity_C >= 0.f)) continue;
    float J[6], r;
    if (!kf_photometric_term(kf_backproject(in_.K, static_cast<float>(x), static_cast<float>(y), z),
                             intensity_C, in_.T_W_C, in_.T_V_W, in_.K_V, in_.intensity_V,
                             in_.grad_x_V, in_.grad_y_V, in_.params, J, &r))
      continue;
    const int k = out.count++;
    out.x[k] = x;
    for (int i = 0; i < 6; ++i) out.J[i][k] = J[i];
    out.r[k] = r;
    out.w[k] = 1.f;
  }
  out.pad();
}

void PhotometricTermContext::row_terms(int y, IcpRowTerms& out) const {
  if (simd_use_scalar()) {
    row_terms_scalar(y, out);
    return;
  }
  out.reserve(in_.width);
  HWY_DYNAMIC_DISPATCH(PhotometricRowLanes)(in_, *points_, y, out);
  out.pad();
}

}  // namespace kf

#endif  // HWY_ONCE
