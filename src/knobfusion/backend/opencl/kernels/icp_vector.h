/* PixelVector (ours): a work-item computes the ICP terms of KF_PIXEL_VECTOR consecutive pixels
 * at once with OpenCL vector types, keeping one vector running sum per term. PoCL's LLVM
 * vectorises neither the scalar pixel loop nor the work-item loop around it; this form is
 * AVX-512 code on a CPU device and plain per-lane code on a GPU. Each lane does the scalar
 * operations of shared/icp.h (kf_icp_point_term, kf_icp_point_weight, kf_sample_bilinear /
 * nearest) in the same order, a rejected lane contributing zero; the sums then differ from the
 * scalar forms only in the order of accumulation. */
#ifndef KF_ICP_VECTOR_H
#define KF_ICP_VECTOR_H

#define KF_VW KF_PIXEL_VECTOR
#include "knobfusion/backend/opencl/kernels/vector_lanes.h"

/* kf_sample_bilinear (interpolate) or kf_sample_nearest at (u, v) for the lanes in `ok`
 * (others read pixel 0 and are not valid); returns the lanes with a valid sample. */
KF_FN kf_vint kf_vsample(__global const kf_float4* map, int width, kf_vfloat u, kf_vfloat v,
                         kf_vint ok, int interpolate, kf_vfloat3* out) {
  if (interpolate) {
    const kf_vint x0 = KF_VCONVERT_INT(floor(u)), y0 = KF_VCONVERT_INT(floor(v));
    const kf_vfloat ax = u - KF_VCONVERT_FLOAT(x0), ay = v - KF_VCONVERT_FLOAT(y0);
    const kf_vint ia = select((kf_vint)0, x0 + y0 * width, ok);
    const kf_vint ib = ia + 1, ic = ia + width, id = ic + 1;
    kf_vfloat aw, bw, cw, dw;
    KF_VGATHER_FIELD(aw, map, ia, .w);
    KF_VGATHER_FIELD(bw, map, ib, .w);
    KF_VGATHER_FIELD(cw, map, ic, .w);
    KF_VGATHER_FIELD(dw, map, id, .w);
    const kf_vint valid = ok & ~((aw <= 0.0f) | (bw <= 0.0f) | (cw <= 0.0f) | (dw <= 0.0f));
    const kf_vfloat wa = (1.0f - ax) * (1.0f - ay), wb = ax * (1.0f - ay);
    const kf_vfloat wc = (1.0f - ax) * ay, wd = ax * ay;
    kf_vfloat a, b, c, d;
    KF_VGATHER_FIELD(a, map, ia, .x);
    KF_VGATHER_FIELD(b, map, ib, .x);
    KF_VGATHER_FIELD(c, map, ic, .x);
    KF_VGATHER_FIELD(d, map, id, .x);
    out->x = wa * a + wb * b + wc * c + wd * d;
    KF_VGATHER_FIELD(a, map, ia, .y);
    KF_VGATHER_FIELD(b, map, ib, .y);
    KF_VGATHER_FIELD(c, map, ic, .y);
    KF_VGATHER_FIELD(d, map, id, .y);
    out->y = wa * a + wb * b + wc * c + wd * d;
    KF_VGATHER_FIELD(a, map, ia, .z);
    KF_VGATHER_FIELD(b, map, ib, .z);
    KF_VGATHER_FIELD(c, map, ic, .z);
    KF_VGATHER_FIELD(d, map, id, .z);
    out->z = wa * a + wb * b + wc * c + wd * d;
    return valid;
  }
  const kf_vint i =
      select((kf_vint)0, KF_VCONVERT_INT(u + 0.5f) + KF_VCONVERT_INT(v + 0.5f) * width, ok);
  kf_vfloat w;
  KF_VGATHER_FIELD(w, map, i, .w);
  KF_VGATHER_FIELD(out->x, map, i, .x);
  KF_VGATHER_FIELD(out->y, map, i, .y);
  KF_VGATHER_FIELD(out->z, map, i, .z);
  return ok & ~(w <= 0.0f);
}

/* kf_huber_weight lane by lane. */
KF_FN kf_vfloat kf_vhuber_weight(kf_vfloat r, float delta) {
  if (delta <= 0.0f) return (kf_vfloat)1.0f;
  const kf_vfloat a = fabs(r);
  return select(delta / a, (kf_vfloat)1.0f, a <= delta);
}

/* kf_icp_point_weight lane by lane (the settings are the same for every lane). */
KF_FN kf_vfloat kf_vpoint_weight(kf_icp_params params, kf_vfloat r, kf_vfloat depth_m) {
  kf_vfloat w = (kf_vfloat)1.0f;
  const float c = params.robust_scale_m;
  if (params.robust_kernel == KF_ICP_ROBUST_HUBER) w = kf_vhuber_weight(r, c);
  if (params.robust_kernel == KF_ICP_ROBUST_TUKEY && c > 0.0f) {
    const kf_vfloat t = r / c;
    const kf_vfloat s = 1.0f - t * t;
    w = select(s * s, (kf_vfloat)0.0f, t * t >= 1.0f);
  }
  if (params.depth_weight_far_m > params.depth_weight_near_m) {
    const kf_vfloat s = (depth_m - params.depth_weight_near_m) /
                        (params.depth_weight_far_m - params.depth_weight_near_m);
    const kf_vfloat d = 1.0f - fmin(fmax(s, 0.0f), 1.0f);
    w *= d * d;
  }
  if (params.noise_ref_depth_m > 0.0f) {
    /* kf_kinect_axial_sigma of the reference, then lane by lane */
    const kf_vfloat dz = depth_m - 0.4f;
    const kf_vfloat ratio =
        kf_kinect_axial_sigma(params.noise_ref_depth_m) / (0.0012f + 0.0019f * dz * dz);
    w *= fmin(ratio * ratio, 1.0f);
  }
  return w;
}

/* The terms of pixels p0 .. p0 + KF_VW - 1 (of n) added to the running sums (pixel_terms of
 * icp.cl for each lane, a lane without a match adding zero). */
KF_FN void pixel_terms_vector(int p0, int n, __global const float* depth,
                              __global const float4* depth_normals, int use_normals,
                              kf_intrinsics K, kf_pose T_W_C, kf_pose T_V_W, kf_intrinsics K_V,
                              __global const kf_float4* model_points,
                              __global const kf_float4* model_normals, kf_icp_params params,
                              float huber_delta, int rotation_only, kf_vfloat* sums) {
  const kf_vint p = p0 + KF_VLANES;
  const kf_vint pc = select((kf_vint)0, p, p < n);
  kf_vfloat d;
  KF_VGATHER(d, depth, pc);
  kf_vint ok = (p < n) & (d > 0.0f);
  if (!any(ok)) return;
  kf_vfloat ncx = 0.0f, ncy = 0.0f, ncz = 0.0f, ncw = 0.0f;
  if (use_normals) {
    KF_VGATHER_FIELD(ncx, depth_normals, pc, .x);
    KF_VGATHER_FIELD(ncy, depth_normals, pc, .y);
    KF_VGATHER_FIELD(ncz, depth_normals, pc, .z);
    KF_VGATHER_FIELD(ncw, depth_normals, pc, .w);
  }
  /* kf_backproject */
  const kf_vfloat xf = KF_VCONVERT_FLOAT(pc % K.width), yf = KF_VCONVERT_FLOAT(pc / K.width);
  const kf_vfloat3 p_C = kf_v3((xf - K.cx) / K.fx * d, (yf - K.cy) / K.fy * d, d);
  /* kf_icp_point_term */
  const kf_vfloat3 p_W = kf_vpose_apply(T_W_C, p_C);
  const kf_vfloat3 p_V = kf_vpose_apply(T_V_W, p_W);
  ok &= ~(p_V.z <= 0.0f);
  const kf_vfloat inv_z = 1.0f / p_V.z;
  const kf_vfloat u = K_V.fx * p_V.x * inv_z + K_V.cx;
  const kf_vfloat v = K_V.fy * p_V.y * inv_z + K_V.cy;
  ok &= (u >= 0.0f) & (v >= 0.0f) & (u <= (float)(K_V.width - 2)) & (v <= (float)(K_V.height - 2));
  if (!any(ok)) return;
  const kf_vfloat u_in = select((kf_vfloat)0.0f, u, ok), v_in = select((kf_vfloat)0.0f, v, ok);
  kf_vfloat3 q_W, n_W;
  ok = kf_vsample(model_points, K_V.width, u_in, v_in, ok, KF_POINT_INTERPOLATION, &q_W);
  ok = kf_vsample(model_normals, K_V.width, u_in, v_in, ok, KF_NORMAL_INTERPOLATION, &n_W);
#if KF_NORMAL_INTERPOLATION
  { /* kf_normalize3 */
    const kf_vfloat len = sqrt(kf_vdot3(n_W, n_W));
    const kf_vfloat inv = 1.0f / len;
    const kf_vint positive = len > 0.0f;
    n_W = kf_v3(select(n_W.x, n_W.x * inv, positive), select(n_W.y, n_W.y * inv, positive),
                select(n_W.z, n_W.z * inv, positive));
  }
#endif
  const kf_vfloat3 diff = kf_v3(p_W.x - q_W.x, p_W.y - q_W.y, p_W.z - q_W.z);
  ok &= ~(kf_vdot3(diff, diff) > params.dist_sq_threshold_m2);
  if (params.min_normal_cos > -1.5f) {
    const kf_vfloat3 n_C_W = kf_v3(T_W_C.m[0] * ncx + T_W_C.m[1] * ncy + T_W_C.m[2] * ncz,
                                   T_W_C.m[4] * ncx + T_W_C.m[5] * ncy + T_W_C.m[6] * ncz,
                                   T_W_C.m[8] * ncx + T_W_C.m[9] * ncy + T_W_C.m[10] * ncz);
    ok &= ~((ncw > 0.0f) & (kf_vdot3(n_C_W, n_W) < params.min_normal_cos));
  }
  /* n_C = R^T n_W; J = [n_C, p_C x n_C]; r = n_W . diff */
  const kf_vfloat3 n_Cm = kf_v3(T_W_C.m[0] * n_W.x + T_W_C.m[4] * n_W.y + T_W_C.m[8] * n_W.z,
                                T_W_C.m[1] * n_W.x + T_W_C.m[5] * n_W.y + T_W_C.m[9] * n_W.z,
                                T_W_C.m[2] * n_W.x + T_W_C.m[6] * n_W.y + T_W_C.m[10] * n_W.z);
  kf_vfloat J[6];
  J[0] = n_Cm.x;
  J[1] = n_Cm.y;
  J[2] = n_Cm.z;
  J[3] = p_C.y * n_Cm.z - p_C.z * n_Cm.y;
  J[4] = p_C.z * n_Cm.x - p_C.x * n_Cm.z;
  J[5] = p_C.x * n_Cm.y - p_C.y * n_Cm.x;
  kf_vfloat r = kf_vdot3(n_W, diff);
  const kf_vfloat pw = kf_vpoint_weight(params, r, p_C.z);
  ok &= ~(pw <= 0.0f);
  const kf_vint scaled = pw < 1.0f;
  const kf_vfloat s = sqrt(pw);
  for (int i = 0; i < 6; ++i) J[i] = select(J[i], J[i] * s, scaled);
  r = select(r, r * s, scaled);
  /* pixel_terms: the kernel's Huber weight, then the 30 terms; a rejected lane adds zero (a
   * select, not a zero weight: its values may be anything). */
  const kf_vfloat w = kf_vhuber_weight(r, huber_delta);
#define KF_VADD(k, term) sums[(k)] += select((kf_vfloat)0.0f, (term), ok)
  const int first = KF_FIRST_TERM(rotation_only);
#if KF_HESSIAN_UNROLL
  KF_UNROLL(6)
#else
  KF_UNROLL(1)
#endif
  for (int i = 0; i < 6; ++i) {
    const kf_vfloat wj = w * J[i];
    for (int j = 0; j <= i; ++j)
      if (i >= first && j >= first) KF_VADD(KF_H + KF_HIDX(i, j), wj * J[j]);
  }
#if KF_NABLA_UNROLL
  KF_UNROLL(6)
#else
  KF_UNROLL(1)
#endif
  for (int i = 0; i < 6; ++i)
    if (i >= first) KF_VADD(KF_G + i, w * J[i] * r);
  KF_VADD(27, w * r * r);
  KF_VADD(28, r * r);
  KF_VADD(29, (kf_vfloat)1.0f);
#undef KF_VADD
}

#endif /* KF_ICP_VECTOR_H */
