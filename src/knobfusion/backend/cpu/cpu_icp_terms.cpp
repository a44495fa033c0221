#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/shared/icp.h"

#if defined(__AVX512F__)
#define KF_ICP_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself (a -Wuninitialized false
// positive wherever those intrinsics are inlined).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <cmath>
#endif

namespace kf {

namespace {
const kf_float4* as_kf(const Image<Float4>& image) {
  static_assert(sizeof(Float4) == sizeof(kf_float4));
  return reinterpret_cast<const kf_float4*>(image.data());
}

void pad(IcpRowTerms& out) {
  for (int k = out.count; k < out.count + kIcpTermPadding; ++k) {
    out.x[k] = 0;
    for (auto& j : out.J) j[k] = 0.f;
    out.r[k] = 0.f;
    out.w[k] = 0.f;
  }
}
}  // namespace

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
    : level_(level),
      settings_(settings),
      T_W_C_(to_kf_pose(T_W_C)),
      T_V_W_(to_kf_pose(level.T_W_V.inverse())),
      K_(to_kf_intrinsics(level.K)),
      K_V_(to_kf_intrinsics(level.K_model)),
      ray_x_(static_cast<std::size_t>(level.depth_m->width())) {
  for (std::size_t x = 0; x < ray_x_.size(); ++x)
    ray_x_[x] = (static_cast<float>(x) - K_.cx) / K_.fx;
}

void IcpTermContext::row_terms_scalar(int y, IcpRowTerms& out) const {
  const DepthImage& depth = *level_.depth_m;
  out.reserve(depth.width());
  out.count = 0;
  const kf_float4* points = as_kf(*level_.model_points_W);
  const kf_float4* normals = as_kf(*level_.model_normals_W);
  for (int x = 0; x < depth.width(); ++x) {
    const float d = depth.at(x, y);
    if (!(d > 0.f)) continue;
    kf_float4 n_C{0, 0, 0, 0};
    if (level_.normals_C != nullptr) {
      const Float4& n = level_.normals_C->at(x, y);
      n_C = kf_float4{n.x, n.y, n.z, n.w};
    }
    float J[6], r;
    const kf_float3 p_C = kf_backproject(K_, static_cast<float>(x), static_cast<float>(y), d);
    if (!kf_icp_point_term(p_C, n_C, T_W_C_, T_V_W_, K_V_, points, normals, settings_.params, J,
                           &r))
      continue;
    const int k = out.count++;
    out.x[k] = x;
    for (int i = 0; i < 6; ++i) out.J[i][k] = J[i];
    out.r[k] = r;
    out.w[k] = kf_huber_weight(r, settings_.huber_delta_m);
  }
  pad(out);
}

#if KF_ICP_AVX512

namespace {

using Mask = __mmask16;
struct V3 {
  __m512 x, y, z;
};

V3 apply(const kf_pose& T, const V3& p, bool translate) {
  auto row = [&](int r) {
    __m512 s = _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(T.m[4 * r]), p.x),
                             _mm512_mul_ps(_mm512_set1_ps(T.m[4 * r + 1]), p.y));
    s = _mm512_add_ps(s, _mm512_mul_ps(_mm512_set1_ps(T.m[4 * r + 2]), p.z));
    return translate ? _mm512_add_ps(s, _mm512_set1_ps(T.m[4 * r + 3])) : s;
  };
  return {row(0), row(1), row(2)};
}

__m512 dot(const V3& a, const V3& b) {
  return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a.x, b.x), _mm512_mul_ps(a.y, b.y)),
                       _mm512_mul_ps(a.z, b.z));
}

// Component c of the kf_float4s at `index` (in float4s).
__m512 gather(Mask m, const kf_float4* map, __m512i index, int c) {
  const __m512i at = _mm512_add_epi32(_mm512_slli_epi32(index, 2), _mm512_set1_epi32(c));
  return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, at, reinterpret_cast<const float*>(map),
                                  4);
}

struct F4 {
  __m512 v[4];  // x, y, z, w
};

// The kf_float4s at `index` for the lanes of m (zeros elsewhere), read as two 64-bit halves per
// lane: half the loads of one 32-bit gather per component.
F4 load_float4(Mask m, const kf_float4* map, __m512i index) {
  const double* base = reinterpret_cast<const double*>(map);
  const __m512i pairs = _mm512_slli_epi32(index, 1);  // in doubles
  const __m256i lo = _mm512_castsi512_si256(pairs), hi = _mm512_extracti32x8_epi32(pairs, 1);
  const __m256i one = _mm256_set1_epi32(1);
  const __mmask8 m_lo = static_cast<__mmask8>(m), m_hi = static_cast<__mmask8>(m >> 8);
  const __m512d zero = _mm512_setzero_pd();
  const __m512 xy_lo = _mm512_castpd_ps(_mm512_mask_i32gather_pd(zero, m_lo, lo, base, 8));
  const __m512 xy_hi = _mm512_castpd_ps(_mm512_mask_i32gather_pd(zero, m_hi, hi, base, 8));
  const __m512 zw_lo =
      _mm512_castpd_ps(_mm512_mask_i32gather_pd(zero, m_lo, _mm256_add_epi32(lo, one), base, 8));
  const __m512 zw_hi =
      _mm512_castpd_ps(_mm512_mask_i32gather_pd(zero, m_hi, _mm256_add_epi32(hi, one), base, 8));
  // Lanes 0..7 from the low gather, 8..15 from the high one; even floats x (z), odd y (w).
  const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  return {{_mm512_permutex2var_ps(xy_lo, even, xy_hi), _mm512_permutex2var_ps(xy_lo, odd, xy_hi),
           _mm512_permutex2var_ps(zw_lo, even, zw_hi), _mm512_permutex2var_ps(zw_lo, odd, zw_hi)}};
}

// kf_sample_bilinear / kf_sample_nearest for the lanes of *m; lanes without a sample leave *m.
V3 sample(Mask* m, const kf_float4* map, int width, __m512 u, __m512 v, bool bilinear) {
  const __m512 zero = _mm512_setzero_ps();
  const __m512i w = _mm512_set1_epi32(width);
  if (!bilinear) {
    const __m512i i = _mm512_add_epi32(
        _mm512_cvttps_epi32(_mm512_add_ps(u, _mm512_set1_ps(0.5f))),
        _mm512_mullo_epi32(_mm512_cvttps_epi32(_mm512_add_ps(v, _mm512_set1_ps(0.5f))), w));
    const F4 s = load_float4(*m, map, i);
    *m &= _mm512_cmp_ps_mask(s.v[3], zero, _CMP_NLE_UQ);
    return {s.v[0], s.v[1], s.v[2]};
  }
  const auto floor_i = [](__m512 t) {
    return _mm512_cvttps_epi32(_mm512_roundscale_ps(t, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
  };
  const __m512i x0 = floor_i(u), y0 = floor_i(v);
  const __m512 ax = _mm512_sub_ps(u, _mm512_cvtepi32_ps(x0));
  const __m512 ay = _mm512_sub_ps(v, _mm512_cvtepi32_ps(y0));
  const __m512i ia = _mm512_add_epi32(x0, _mm512_mullo_epi32(y0, w));
  const __m512i ic = _mm512_add_epi32(ia, w), one_i = _mm512_set1_epi32(1);
  const F4 corner[4] = {load_float4(*m, map, ia), load_float4(*m, map, _mm512_add_epi32(ia, one_i)),
                        load_float4(*m, map, ic),
                        load_float4(*m, map, _mm512_add_epi32(ic, one_i))};
  for (const F4& c : corner) *m &= _mm512_cmp_ps_mask(c.v[3], zero, _CMP_NLE_UQ);
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 bx = _mm512_sub_ps(one, ax), by = _mm512_sub_ps(one, ay);
  const __m512 weight[4] = {_mm512_mul_ps(bx, by), _mm512_mul_ps(ax, by), _mm512_mul_ps(bx, ay),
                            _mm512_mul_ps(ax, ay)};
  __m512 out[3];
  for (int c = 0; c < 3; ++c) {
    __m512 s = _mm512_mul_ps(weight[0], corner[0].v[c]);
    for (int k = 1; k < 4; ++k) s = _mm512_add_ps(s, _mm512_mul_ps(weight[k], corner[k].v[c]));
    out[c] = s;
  }
  return {out[0], out[1], out[2]};
}

bool has_point_weights(const kf_icp_params& params) {
  return params.robust_kernel != KF_ICP_ROBUST_NONE ||
         params.depth_weight_far_m > params.depth_weight_near_m || params.noise_ref_depth_m > 0.f;
}

// The weights of kf_icp_point_weight, folded in as kf_icp_point_term does (sqrt(w) J,
// sqrt(w) r; a match of weight 0 is dropped), lane by lane on the compressed terms so that
// the vector path gives the scalar path's terms.
void fold_point_weights(const kf_icp_params& params, const float* d_row, IcpRowTerms& out) {
  int kept = 0;
  for (int k = 0; k < out.count; ++k) {
    const float w = kf_icp_point_weight(params, out.r[k], d_row[out.x[k]]);
    if (w <= 0.f) continue;
    const float s = w < 1.f ? std::sqrt(w) : 1.f;
    out.x[kept] = out.x[k];
    for (auto& j : out.J) j[kept] = j[k] * s;
    out.r[kept] = out.r[k] * s;
    out.w[kept] = out.w[k];
    ++kept;
  }
  out.count = kept;
}

}  // namespace

void IcpTermContext::row_terms(int y, IcpRowTerms& out) const {
  const DepthImage& depth = *level_.depth_m;
  const int width = depth.width();
  out.reserve(width);
  out.count = 0;
  const kf_icp_params& params = settings_.params;
  const kf_float4* points = as_kf(*level_.model_points_W);
  const kf_float4* normals = as_kf(*level_.model_normals_W);
  const float* d_row = &depth.at(0, y);
  const kf_float4* n_row = level_.normals_C != nullptr
                               ? as_kf(*level_.normals_C) + static_cast<std::size_t>(y) * width
                               : nullptr;
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 ray_y = _mm512_set1_ps((static_cast<float>(y) - K_.cy) / K_.fy);
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int x0 = 0; x0 < width; x0 += 16) {
    const Mask tail = width - x0 >= 16 ? Mask(0xffff) : Mask((1u << (width - x0)) - 1);
    const __m512 d = _mm512_maskz_loadu_ps(tail, d_row + x0);
    Mask keep = tail & _mm512_cmp_ps_mask(d, zero, _CMP_GT_OQ);
    if (keep == 0) continue;
    // = kf_backproject, its divisions done once per column and row.
    const V3 p_C{_mm512_mul_ps(_mm512_maskz_loadu_ps(tail, ray_x_.data() + x0), d),
                 _mm512_mul_ps(ray_y, d), d};
    // kf_icp_point_term, lane by lane.
    const V3 p_W = apply(T_W_C_, p_C, true);
    const V3 p_V = apply(T_V_W_, p_W, true);
    keep &= _mm512_cmp_ps_mask(p_V.z, zero, _CMP_NLE_UQ);  // kf_project: !(z <= 0)
    const __m512 inv_z = _mm512_div_ps(one, p_V.z);
    const __m512 u =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(K_V_.fx), p_V.x), inv_z),
                      _mm512_set1_ps(K_V_.cx));
    const __m512 v =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(K_V_.fy), p_V.y), inv_z),
                      _mm512_set1_ps(K_V_.cy));
    // The 2x2 footprint inside the map (a NaN fails it too, before it becomes an index).
    keep &= _mm512_cmp_ps_mask(u, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(v, zero, _CMP_GE_OQ) &
            _mm512_cmp_ps_mask(u, _mm512_set1_ps(static_cast<float>(K_V_.width - 2)), _CMP_LE_OQ) &
            _mm512_cmp_ps_mask(v, _mm512_set1_ps(static_cast<float>(K_V_.height - 2)), _CMP_LE_OQ);
    if (keep == 0) continue;
    const V3 q_W = sample(&keep, points, K_V_.width, u, v, params.interpolate_points != 0);
    V3 n_W = sample(&keep, normals, K_V_.width, u, v, params.interpolate_normals != 0);
    if (params.interpolate_normals) {  // kf_normalize3
      const __m512 len = _mm512_sqrt_ps(dot(n_W, n_W));
      const Mask positive = _mm512_cmp_ps_mask(len, zero, _CMP_GT_OQ);
      const __m512 inv = _mm512_div_ps(one, len);
      n_W = {_mm512_mask_mul_ps(n_W.x, positive, n_W.x, inv),
             _mm512_mask_mul_ps(n_W.y, positive, n_W.y, inv),
             _mm512_mask_mul_ps(n_W.z, positive, n_W.z, inv)};
    }
    const V3 diff{_mm512_sub_ps(p_W.x, q_W.x), _mm512_sub_ps(p_W.y, q_W.y),
                  _mm512_sub_ps(p_W.z, q_W.z)};
    keep &= _mm512_cmp_ps_mask(dot(diff, diff), _mm512_set1_ps(params.dist_sq_threshold_m2),
                               _CMP_NGT_UQ);
    if (n_row != nullptr && params.min_normal_cos > -1.5f) {
      const __m512i at = _mm512_add_epi32(_mm512_set1_epi32(x0), lane);
      const Mask has = keep & _mm512_cmp_ps_mask(gather(keep, n_row, at, 3), zero, _CMP_GT_OQ);
      const V3 n_C{gather(has, n_row, at, 0), gather(has, n_row, at, 1), gather(has, n_row, at, 2)};
      keep &= ~(has & _mm512_cmp_ps_mask(dot(apply(T_W_C_, n_C, false), n_W),
                                         _mm512_set1_ps(params.min_normal_cos), _CMP_LT_OQ));
    }
    if (keep == 0) continue;
    // n_C = R^T n_W, J = [n_C, p_C x n_C], r = n_W . diff.
    const float* m = T_W_C_.m;
    auto column = [&](int c) {
      return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[c]), n_W.x),
                                         _mm512_mul_ps(_mm512_set1_ps(m[4 + c]), n_W.y)),
                           _mm512_mul_ps(_mm512_set1_ps(m[8 + c]), n_W.z));
    };
    const V3 n_Cm{column(0), column(1), column(2)};
    const __m512 J[6] = {n_Cm.x,
                         n_Cm.y,
                         n_Cm.z,
                         _mm512_sub_ps(_mm512_mul_ps(p_C.y, n_Cm.z), _mm512_mul_ps(p_C.z, n_Cm.y)),
                         _mm512_sub_ps(_mm512_mul_ps(p_C.z, n_Cm.x), _mm512_mul_ps(p_C.x, n_Cm.z)),
                         _mm512_sub_ps(_mm512_mul_ps(p_C.x, n_Cm.y), _mm512_mul_ps(p_C.y, n_Cm.x))};
    const __m512 r = dot(n_W, diff);
    __m512 w = one;  // kf_huber_weight
    if (settings_.huber_delta_m > 0.0f) {
      const __m512 delta = _mm512_set1_ps(settings_.huber_delta_m), a = _mm512_abs_ps(r);
      w = _mm512_mask_div_ps(one, ~_mm512_cmp_ps_mask(a, delta, _CMP_LE_OQ), delta, a);
    }
    const int k = out.count;
    _mm512_mask_compressstoreu_epi32(out.x.data() + k, keep,
                                     _mm512_add_epi32(_mm512_set1_epi32(x0), lane));
    for (int i = 0; i < 6; ++i) _mm512_mask_compressstoreu_ps(out.J[i].data() + k, keep, J[i]);
    _mm512_mask_compressstoreu_ps(out.r.data() + k, keep, r);
    _mm512_mask_compressstoreu_ps(out.w.data() + k, keep, w);
    out.count += __builtin_popcount(keep);
  }
  if (has_point_weights(params)) fold_point_weights(params, d_row, out);
  pad(out);
}

#else

void IcpTermContext::row_terms(int y, IcpRowTerms& out) const {
  row_terms_scalar(y, out);
}

#endif

}  // namespace kf
