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

// kf_bilinear_scalar: (1 - ay) ((1 - ax) a + ax b) + ay ((1 - ax) c + ax d).
HWY_INLINE VF bilinear(const float* image, const Footprint& f) {
  const DF d;
  const VF one = hn::Set(d, 1.0f);
  const VF a = hn::GatherIndex(d, image, f.a), b = hn::GatherIndex(d, image, f.b);
  const VF c = hn::GatherIndex(d, image, f.c), e = hn::GatherIndex(d, image, f.d);
  const VF bx = hn::Sub(one, f.ax), by = hn::Sub(one, f.ay);
  const VF top = hn::Add(hn::Mul(bx, a), hn::Mul(f.ax, b));
  const VF bottom = hn::Add(hn::Mul(bx, c), hn::Mul(f.ax, e));
  return hn::Add(hn::Mul(by, top), hn::Mul(f.ay, bottom));
}

// Row r of R^T v for the rotation of T: (m[r] x + m[4 + r] y) + m[8 + r] z.
HWY_INLINE VF transposed_row(const kf_pose& T, int r, const Vec3& v) {
  const DF d;
  return hn::Add(pose_row_xy(hn::Set(d, T.m[r]), hn::Set(d, T.m[4 + r]), v.v[0], v.v[1]),
                 hn::Mul(hn::Set(d, T.m[8 + r]), v.v[2]));
}

}  // namespace

void PhotometricRowLanes(const PhotometricTermInputs& in, int y, IcpRowTerms& out) {
  const DF d;
  const DI di;
  const int n = static_cast<int>(hn::Lanes(d));
  const int width = in.width;
  const float* d_row = in.depth + static_cast<std::size_t>(y) * width;
  const float* i_row = in.intensity + static_cast<std::size_t>(y) * width;
  const VF zero = hn::Zero(d);
  const VF ray_y = hn::Set(d, (static_cast<float>(y) - in.K.cy) / in.K.fy);
  const VF max_u = hn::Set(d, static_cast<float>(in.K_V.width - 2));
  const VF max_v = hn::Set(d, static_cast<float>(in.K_V.height - 2));
  const VF min_gradient_sq = hn::Set(d, in.params.min_gradient_sq);
  const VF max_abs_residual = hn::Set(d, in.params.max_abs_residual);
  const VF fx = hn::Set(d, in.K_V.fx), fy = hn::Set(d, in.K_V.fy), one = hn::Set(d, 1.0f);
  alignas(HWY_MAX_BYTES) float tail_d[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_i[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_ray[HWY_MAX_BYTES / sizeof(float)];
  out.count = 0;
  for (int x0 = 0; x0 < width; x0 += n) {
    const VF depth = hn::LoadU(d, row_or_padded_tail(d_row, x0, width, tail_d));
    const VF intensity_C = hn::LoadU(d, row_or_padded_tail(i_row, x0, width, tail_i));
    // !(d > 0): no reading; !(I_C >= 0): no (selected) intensity.
    MF keep = hn::And(hn::Gt(depth, zero), hn::Ge(intensity_C, zero));
    if (hn::AllFalse(d, keep)) continue;
    const VF ray = hn::LoadU(d, row_or_padded_tail(in.ray_x, x0, width, tail_ray));
    const Vec3 p_C{{hn::Mul(ray, depth), hn::Mul(ray_y, depth), depth}};
    const Vec3 p_V = pose_apply(in.T_V_W, pose_apply(in.T_W_C, p_C));
    keep = hn::AndNot(hn::Le(p_V.v[2], zero), keep);  // kf_project: z <= 0 fails
    const auto [u, v] = project(LaneIntrinsics(in.K_V), p_V);
    keep = hn::And(keep, hn::And(hn::And(hn::Ge(u, zero), hn::Ge(v, zero)),
                                 hn::And(hn::Le(u, max_u), hn::Le(v, max_v))));
    if (hn::AllFalse(d, keep)) continue;
    const Footprint f = footprint(keep, in.K_V.width, u, v);
    // kf_sample_intensity: any corner < 0 has no intensity.
    for (const VI& corner : {f.a, f.b, f.c, f.d})
      keep = hn::AndNot(hn::Lt(hn::GatherIndex(d, in.intensity_V, corner), zero), keep);
    if (hn::AllFalse(d, keep)) continue;
    const VF intensity_V = bilinear(in.intensity_V, f);
    const VF gx = bilinear(in.grad_x_V, f), gy = bilinear(in.grad_y_V, f);
    keep = hn::AndNot(hn::Lt(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), min_gradient_sq), keep);
    const VF r = hn::Sub(intensity_V, intensity_C);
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
    const VF J[6] = {a.v[0],
                     a.v[1],
                     a.v[2],
                     hn::Sub(hn::Mul(p_C.v[1], a.v[2]), hn::Mul(p_C.v[2], a.v[1])),
                     hn::Sub(hn::Mul(p_C.v[2], a.v[0]), hn::Mul(p_C.v[0], a.v[2])),
                     hn::Sub(hn::Mul(p_C.v[0], a.v[1]), hn::Mul(p_C.v[1], a.v[0]))};
    const Compressor<> compact(keep);
    const int k = out.count;
    compact.store(hn::Iota(di, x0), di, out.x.data() + k);
    for (int i = 0; i < 6; ++i) compact.store(J[i], d, out.J[i].data() + k);
    compact.store(r, d, out.r.data() + k);
    out.count += static_cast<int>(compact.store(one, d, out.w.data() + k));
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include "knobfusion/backend/photometric_equations.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/simd_target.hpp"

namespace kf {

HWY_EXPORT(PhotometricRowLanes);

PhotometricTermContext::PhotometricTermContext(const PhotometricLevelData& level, const Pose& T_W_C,
                                               const kf_photometric_params& params)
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
  HWY_DYNAMIC_DISPATCH(PhotometricRowLanes)(in_, y, out);
  out.pad();
}

}  // namespace kf

#endif  // HWY_ONCE
