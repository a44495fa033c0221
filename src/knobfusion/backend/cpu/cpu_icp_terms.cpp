// The ICP point terms of a row (cpu_icp_terms.hpp): shared/icp.h's kf_icp_point_term, in
// Highway lanes for any lane count (each lane does that function's float operations in the same
// order: explicit Mul then Add, no fused multiply-add, exact Div and Sqrt, the scalar's
// comparisons with their NaN outcomes), or pixel by pixel through the function itself.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_icp_terms.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include <cstring>

#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/core/lane_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

namespace {

struct F4 {
  VF x, y, z, w;
};

// The float4s map[at[0]], map[at[4]], map[at[8]], ... as the 128-bit blocks of one vector.
template <class D>
HWY_INLINE hn::Vec<D> load_blocks(D d, const kf_float4* map, const int32_t* at) {
  if constexpr (hn::MaxLanes(D()) == 4) {
    return hn::LoadU(d, &map[at[0]].x);
  } else {
    const hn::Half<D> dh;
    return hn::Combine(d, load_blocks(dh, map, at + hn::Lanes(dh)), load_blocks(dh, map, at));
  }
}

// The kf_float4s map[index], one per lane. Every index must be in the map: the caller zeroes
// those of inactive lanes (Highway 1.0 has no masked gather), whose values are then ignored.
// One 128-bit load per float4 and a 4x4 transpose per block: cheaper than gathers (on Zen 4,
// whose gathers are microcoded, the whole row took 1.3-1.5x longer with them).
HWY_INLINE F4 load_float4(const kf_float4* map, VI index) {
  const DF d;
  const hn::Repartition<uint64_t, DF> d64;
  alignas(HWY_MAX_BYTES) int32_t at[HWY_MAX_BYTES / sizeof(int32_t)];
  hn::Store(index, DI(), at);
  // Block b of q[j] holds the float4 of lane 4b + j.
  const VF q0 = load_blocks(d, map, at), q1 = load_blocks(d, map, at + 1);
  const VF q2 = load_blocks(d, map, at + 2), q3 = load_blocks(d, map, at + 3);
  const auto xy01 = hn::BitCast(d64, hn::InterleaveLower(d, q0, q1));  // x0 x1 y0 y1
  const auto xy23 = hn::BitCast(d64, hn::InterleaveLower(d, q2, q3));
  const auto zw01 = hn::BitCast(d64, hn::InterleaveUpper(d, q0, q1));  // z0 z1 w0 w1
  const auto zw23 = hn::BitCast(d64, hn::InterleaveUpper(d, q2, q3));
  return {hn::BitCast(d, hn::InterleaveLower(d64, xy01, xy23)),
          hn::BitCast(d, hn::InterleaveUpper(d64, xy01, xy23)),
          hn::BitCast(d, hn::InterleaveLower(d64, zw01, zw23)),
          hn::BitCast(d, hn::InterleaveUpper(d64, zw01, zw23))};
}

// kf_sample_bilinear / kf_sample_nearest for the lanes of *keep; lanes without a sample (a
// corner with w <= 0) leave *keep.
HWY_INLINE Vec3 sample(MF* keep, const kf_float4* map, int width, VF u, VF v, bool bilinear) {
  const DF d;
  const DI di;
  const VF zero = hn::Zero(d);
  const VI w = hn::Set(di, width);
  const auto valid = [&](VI i) { return hn::IfThenElseZero(to_i(*keep), i); };
  if (!bilinear) {
    const VF half = hn::Set(d, 0.5f);
    const VI i = hn::Add(hn::ConvertTo(di, hn::Add(u, half)),
                         hn::Mul(hn::ConvertTo(di, hn::Add(v, half)), w));
    const F4 s = load_float4(map, valid(i));
    *keep = hn::AndNot(hn::Le(s.w, zero), *keep);  // `w <= 0` fails; a NaN w passes
    return {{s.x, s.y, s.z}};
  }
  const VI x0 = hn::ConvertTo(di, hn::Floor(u)), y0 = hn::ConvertTo(di, hn::Floor(v));
  const VF ax = hn::Sub(u, hn::ConvertTo(d, x0)), ay = hn::Sub(v, hn::ConvertTo(d, y0));
  const VI ia = valid(hn::Add(x0, hn::Mul(y0, w)));
  const VI ic = hn::Add(ia, w), one_i = hn::Set(di, 1);
  const F4 corner[4] = {load_float4(map, ia), load_float4(map, hn::Add(ia, one_i)),
                        load_float4(map, ic), load_float4(map, hn::Add(ic, one_i))};
  for (const F4& c : corner) *keep = hn::AndNot(hn::Le(c.w, zero), *keep);
  const VF one = hn::Set(d, 1.0f);
  const VF bx = hn::Sub(one, ax), by = hn::Sub(one, ay);
  const VF weight[4] = {hn::Mul(bx, by), hn::Mul(ax, by), hn::Mul(bx, ay), hn::Mul(ax, ay)};
  const auto blend = [&](VF F4::*c) {
    VF s = hn::Mul(weight[0], corner[0].*c);
    for (int k = 1; k < 4; ++k) s = hn::Add(s, hn::Mul(weight[k], corner[k].*c));
    return s;
  };
  return {{blend(&F4::x), blend(&F4::y), blend(&F4::z)}};
}

// kf_icp_point_weight(params, r, depth_m), lane by lane (lane_fmin / lane_fmax: KF_FMIN /
// KF_FMAX with their NaN outcomes).
HWY_INLINE VF point_weight(const kf_icp_params& params, VF r, VF depth_m) {
  const DF d;
  const VF zero = hn::Zero(d), one = hn::Set(d, 1.0f);
  VF w = one;
  if (params.robust_kernel == KF_ICP_ROBUST_HUBER && !(params.robust_scale_m <= 0.0f))
    w = huber_weight(r, hn::Set(d, params.robust_scale_m));
  if (params.robust_kernel == KF_ICP_ROBUST_TUKEY && !(params.robust_scale_m <= 0.0f)) {
    const VF t = hn::Div(r, hn::Set(d, params.robust_scale_m));
    const VF tt = hn::Mul(t, t), s = hn::Sub(one, tt);
    w = hn::IfThenZeroElse(hn::Ge(tt, one), hn::Mul(s, s));
  }
  if (params.depth_weight_far_m > params.depth_weight_near_m) {
    const VF s = hn::Div(hn::Sub(depth_m, hn::Set(d, params.depth_weight_near_m)),
                         hn::Set(d, params.depth_weight_far_m - params.depth_weight_near_m));
    const VF near = hn::Sub(one, lane_fmin(lane_fmax(s, zero), one));
    w = hn::Mul(w, hn::Mul(near, near));
  }
  if (params.noise_ref_depth_m > 0.0f) {
    // kf_kinect_axial_sigma(z) = 0.0012 + (0.0019 (z - 0.4)) (z - 0.4)
    const VF dz = hn::Sub(depth_m, hn::Set(d, 0.4f));
    const VF sigma = hn::Add(hn::Set(d, 0.0012f), hn::Mul(hn::Mul(hn::Set(d, 0.0019f), dz), dz));
    const VF ratio = hn::Div(hn::Set(d, kf_kinect_axial_sigma(params.noise_ref_depth_m)), sigma);
    w = hn::Mul(w, lane_fmin(hn::Mul(ratio, ratio), one));
  }
  return w;
}

}  // namespace

// The accepted terms of row y into out (out.count of them; out has room for the row and its
// padding).
void RowTermsLanes(const IcpTermInputs& in, int y, IcpRowTerms& out) {
  const DF d;
  const DI di;
  const int n = static_cast<int>(hn::Lanes(d));
  const int width = in.width;
  const kf_icp_params& params = in.params;
  const float* d_row = in.depth + static_cast<std::size_t>(y) * width;
  const kf_float4* n_row = in.normals_C != nullptr && params.min_normal_cos > -1.5f
                               ? in.normals_C + static_cast<std::size_t>(y) * width
                               : nullptr;
  const VF zero = hn::Zero(d), one = hn::Set(d, 1.0f);
  const VF ray_y = hn::Set(d, (static_cast<float>(y) - in.K.cy) / in.K.fy);
  const VF max_u = hn::Set(d, static_cast<float>(in.K_V.width - 2));
  const VF max_v = hn::Set(d, static_cast<float>(in.K_V.height - 2));
  // The row's last, partial vector is read from copies padded with holes (depth 0).
  alignas(HWY_MAX_BYTES) float tail_d[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) float tail_ray[HWY_MAX_BYTES / sizeof(float)];
  alignas(HWY_MAX_BYTES) kf_float4 tail_n[HWY_MAX_BYTES / sizeof(float)];
  out.count = 0;
  for (int x0 = 0; x0 < width; x0 += n) {
    const float* dp = row_or_padded_tail(d_row, x0, width, tail_d);
    const float* rp = row_or_padded_tail(in.ray_x, x0, width, tail_ray);
    const kf_float4* np = n_row != nullptr ? row_or_padded_tail(n_row, x0, width, tail_n) : nullptr;
    const VF depth = hn::LoadU(d, dp);
    MF keep = hn::Gt(depth, zero);  // !(d > 0) has no reading
    if (hn::AllFalse(d, keep)) continue;
    // = kf_backproject, its divisions done once per column and row.
    const Vec3 p_C{{hn::Mul(hn::LoadU(d, rp), depth), hn::Mul(ray_y, depth), depth}};
    // kf_icp_point_term, lane by lane.
    const Vec3 p_W = pose_apply(in.T_W_C, p_C);
    const Vec3 p_V = pose_apply(in.T_V_W, p_W);
    keep = hn::AndNot(hn::Le(p_V.v[2], zero), keep);  // kf_project: z <= 0 fails
    const auto [u, v] = project(LaneIntrinsics(in.K_V), p_V);
    // The 2x2 footprint inside the map (ordered compares: a NaN fails, before it is an index).
    keep = hn::And(keep, hn::And(hn::And(hn::Ge(u, zero), hn::Ge(v, zero)),
                                 hn::And(hn::Le(u, max_u), hn::Le(v, max_v))));
    if (hn::AllFalse(d, keep)) continue;
    const Vec3 q_W =
        sample(&keep, in.model_points_W, in.K_V.width, u, v, params.interpolate_points != 0);
    Vec3 n_W =
        sample(&keep, in.model_normals_W, in.K_V.width, u, v, params.interpolate_normals != 0);
    if (params.interpolate_normals) {  // kf_normalize3
      const VF len = length3(n_W);
      const MF positive = hn::Gt(len, zero);
      const VF inv = hn::Div(one, len);
      for (VF& c : n_W.v) c = hn::IfThenElse(positive, hn::Mul(c, inv), c);
    }
    Vec3 diff;
    for (int a = 0; a < 3; ++a) diff.v[a] = hn::Sub(p_W.v[a], q_W.v[a]);
    // `> threshold` fails; a NaN distance passes, as in the scalar.
    keep = hn::AndNot(hn::Gt(dot3(diff, diff), hn::Set(d, params.dist_sq_threshold_m2)), keep);
    if (np != nullptr) {  // the normal gate, where the depth normal is known (w > 0)
      F4 nc;
      hn::LoadInterleaved4(d, &np->x, nc.x, nc.y, nc.z, nc.w);
      const MF has = hn::And(keep, hn::Gt(nc.w, zero));
      const VF cos = dot3(pose_rotate(in.T_W_C, Vec3{{nc.x, nc.y, nc.z}}), n_W);
      keep = hn::AndNot(hn::And(has, hn::Lt(cos, hn::Set(d, params.min_normal_cos))), keep);
    }
    if (hn::AllFalse(d, keep)) continue;
    // n_C = R^T n_W (the rows of R are the columns of R^T), J = [n_C, p_C x n_C],
    // r = n_W . diff.
    const float* m = in.T_W_C.m;
    const auto column = [&](int c) {
      return hn::Add(pose_row_xy(hn::Set(d, m[c]), hn::Set(d, m[4 + c]), n_W.v[0], n_W.v[1]),
                     hn::Mul(hn::Set(d, m[8 + c]), n_W.v[2]));
    };
    const VF n_Cx = column(0), n_Cy = column(1), n_Cz = column(2);
    VF J[6] = {n_Cx,
               n_Cy,
               n_Cz,
               hn::Sub(hn::Mul(p_C.v[1], n_Cz), hn::Mul(p_C.v[2], n_Cy)),
               hn::Sub(hn::Mul(p_C.v[2], n_Cx), hn::Mul(p_C.v[0], n_Cz)),
               hn::Sub(hn::Mul(p_C.v[0], n_Cy), hn::Mul(p_C.v[1], n_Cx))};
    VF r = dot3(n_W, diff);
    if (kf_icp_has_point_weights(params)) {
      // kf_icp_point_term's weight: a match of weight <= 0 is dropped (a NaN weight is kept,
      // unscaled), one below 1 scales J and r by its square root.
      const VF w_point = point_weight(params, r, p_C.v[2]);
      keep = hn::AndNot(hn::Le(w_point, zero), keep);
      fold_weight(w_point, J, r);
      if (hn::AllFalse(d, keep)) continue;
    }
    // The backend's own Huber weight (IcpPassSettings::huber_delta_m), kept apart from J and r.
    const VF w = in.huber_delta_m > 0.0f ? huber_weight(r, hn::Set(d, in.huber_delta_m)) : one;
    // The accepted lanes, compacted (whole vectors are stored: the row's padding has room).
    const Compressor<> compact(keep);
    const int k = out.count;
    compact.store(hn::Iota(di, x0), di, out.x.data() + k);  // x0 + the lane: the pixel
    for (int i = 0; i < 6; ++i) compact.store(J[i], d, out.J[i].data() + k);
    compact.store(r, d, out.r.data() + k);
    out.count += static_cast<int>(compact.store(w, d, out.w.data() + k));
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/simd_target.hpp"

namespace kf {

HWY_EXPORT(RowTermsLanes);

namespace {

const kf_float4* as_kf(const Image<Float4>& image) {
  static_assert(sizeof(Float4) == sizeof(kf_float4));
  return reinterpret_cast<const kf_float4*>(image.data());
}

}  // namespace

void IcpRowTerms::pad() {
  std::fill_n(x.begin() + count, kIcpTermPadding, 0);
  for (auto& j : J) std::fill_n(j.begin() + count, kIcpTermPadding, 0.f);
  std::fill_n(r.begin() + count, kIcpTermPadding, 0.f);
  std::fill_n(w.begin() + count, kIcpTermPadding, 0.f);
}

void IcpRowTerms::reserve(int width) {
  const std::size_t n = static_cast<std::size_t>(width + kIcpTermPadding);
  if (x.size() >= n) return;
  x.resize(n);
  for (auto& j : J) j.resize(n);
  r.resize(n);
  w.resize(n);
}

IcpTermContext::IcpTermContext(const IcpLevelData& level, const Pose& T_W_C,
                               const IcpPassSettings& settings)
    : level_(level), ray_x_(static_cast<std::size_t>(level.depth_m->width())) {
  in_.depth = level.depth_m->data();
  in_.normals_C = level.normals_C != nullptr ? as_kf(*level.normals_C) : nullptr;
  in_.model_points_W = as_kf(*level.model_points_W);
  in_.model_normals_W = as_kf(*level.model_normals_W);
  in_.width = level.depth_m->width();
  in_.T_W_C = to_kf_pose(T_W_C);
  in_.T_V_W = to_kf_pose(level.T_W_V.inverse());
  in_.K = to_kf_intrinsics(level.K);
  in_.K_V = to_kf_intrinsics(level.K_model);
  in_.params = settings.params;
  in_.huber_delta_m = settings.huber_delta_m;
  for (std::size_t x = 0; x < ray_x_.size(); ++x)
    ray_x_[x] = (static_cast<float>(x) - in_.K.cx) / in_.K.fx;
  in_.ray_x = ray_x_.data();
}

void IcpTermContext::row_terms_scalar(int y, IcpRowTerms& out) const {
  const DepthImage& depth = *level_.depth_m;
  out.reserve(depth.width());
  out.count = 0;
  for (int x = 0; x < depth.width(); ++x) {
    const float d = depth.at(x, y);
    if (!(d > 0.f)) continue;
    kf_float4 n_C{0, 0, 0, 0};
    if (level_.normals_C != nullptr) {
      const Float4& n = level_.normals_C->at(x, y);
      n_C = kf_float4{n.x, n.y, n.z, n.w};
    }
    float J[6], r;
    const kf_float3 p_C = kf_backproject(in_.K, static_cast<float>(x), static_cast<float>(y), d);
    if (!kf_icp_point_term(p_C, n_C, in_.T_W_C, in_.T_V_W, in_.K_V, in_.model_points_W,
                           in_.model_normals_W, in_.params, J, &r))
      continue;
    const int k = out.count++;
    out.x[k] = x;
    for (int i = 0; i < 6; ++i) out.J[i][k] = J[i];
    out.r[k] = r;
    out.w[k] = kf_huber_weight(r, in_.huber_delta_m);
  }
  out.pad();
}

void IcpTermContext::row_terms(int y, IcpRowTerms& out) const {
  if (simd_use_scalar()) {
    row_terms_scalar(y, out);
    return;
  }
  out.reserve(in_.width);
  HWY_DYNAMIC_DISPATCH(RowTermsLanes)(in_, y, out);
  out.pad();
}

}  // namespace kf

#endif  // HWY_ONCE
