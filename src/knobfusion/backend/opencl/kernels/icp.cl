/* ICP normal equations (the paper's Section IV-D) with its knobs:
 *   KF_POINT_INTERPOLATION, KF_NORMAL_INTERPOLATION  bilinear or nearest model lookups (the
 *                        paper's NormalInterpolation did nothing; here it does)
 *   KF_BRANCH            1: rotation-only passes compute only the rotation terms; 0: all 6 DoF
 *   KF_HESSIAN_UNROLL, KF_NABLA_UNROLL  unrolled or rolled term computation
 *   KF_HESSIAN_SUMTYPE, KF_NABLA_SUMTYPE  0 loop, 1 unrolled, 2 shift register of depth
 *                        KF_SHIFT_REGISTER (independent partial sums, rotated per pixel)
 *   KF_FLATTEN_LOOP      one pixel loop, or rows then columns
 *   KF_USE_WI            0 one work-item over all pixels; 1 work-groups of KF_WG_SIZE reducing
 *                        in local memory (each group writes one partial sum)
 *   KF_PIXEL_VECTOR      (ours) 8 or 16 pixels per step as OpenCL vectors (icp_vector.h); 1 the
 *                        scalar loop
 * The per-pixel residual and Jacobian are shared/icp.h's, the CPU backend's. Outputs per
 * partial: H (21 lower-triangular terms, row by row), g (6), sum w r^2, sum r^2, count.
 *
 * photometric_terms: the photometric system (shared/photometric.h) in the same layout, with
 * the same work distribution (KF_USE_WI, KF_WG_SIZE, KF_FLATTEN_LOOP), unrolling and sum types;
 * KF_PIXEL_VECTOR and KF_BRANCH are ICP's only (the photometric loop is scalar, all 6 DoF). */
#include "knobfusion/backend/opencl/kernels/kernel_common.h"
#include "knobfusion/shared/icp.h"
#include "knobfusion/shared/photometric.h"

#define KF_ICP_TERMS 30
#define KF_H 0
#define KF_G 21

/* The first of the 6 DoF whose terms are computed: Branch skips translation (0-2) in
 * rotation-only passes. */
#define KF_FIRST_TERM(rotation_only) ((KF_BRANCH && (rotation_only)) ? 3 : 0)

/* Index of H(i, j), j <= i, in the row-by-row lower triangle. */
#define KF_HIDX(i, j) ((i) * ((i) + 1) / 2 + (j))

/* A term's weighted products into t[30], the DoF before `first` zero. */
KF_FN void store_terms(const float* J, float r, float w, int first, float* t) {
#if KF_HESSIAN_UNROLL
  KF_UNROLL(6)
#else
  KF_UNROLL(1)
#endif
  for (int i = 0; i < 6; ++i) {
    const float wj = w * J[i];
    for (int j = 0; j <= i; ++j)
      t[KF_H + KF_HIDX(i, j)] = (i >= first && j >= first) ? wj * J[j] : 0.0f;
  }
#if KF_NABLA_UNROLL
  KF_UNROLL(6)
#else
  KF_UNROLL(1)
#endif
  for (int i = 0; i < 6; ++i) t[KF_G + i] = i >= first ? w * J[i] * r : 0.0f;
  t[27] = w * r * r;
  t[28] = r * r;
  t[29] = 1.0f;
}

/* One pixel's weighted terms into t[30]; returns 0 when the pixel has no match. */
KF_FN int pixel_terms(int x, int y, __global const float* depth,
                      __global const float4* depth_normals, int use_normals, kf_intrinsics K,
                      kf_pose T_W_C, kf_pose T_V_W, kf_intrinsics K_V,
                      __global const kf_float4* model_points,
                      __global const kf_float4* model_normals, kf_icp_params params,
                      float huber_delta, int rotation_only, float* t) {
  const float d = depth[x + y * K.width];
  if (!(d > 0.0f)) return 0;
  kf_float4 n_C;
  n_C.x = n_C.y = n_C.z = n_C.w = 0.0f;
  if (use_normals) {
    const float4 n = depth_normals[x + y * K.width];
    n_C.x = n.x;
    n_C.y = n.y;
    n_C.z = n.z;
    n_C.w = n.w;
  }
  float J[6], r;
  const kf_float3 p_C = kf_backproject(K, (float)x, (float)y, d);
  if (!kf_icp_point_term(p_C, n_C, T_W_C, T_V_W, K_V, model_points, model_normals, params, J, &r))
    return 0;
  store_terms(J, r, kf_huber_weight(r, huber_delta), KF_FIRST_TERM(rotation_only), t);
  return 1;
}

/* Adds t into the running sums as the sum-type knobs say. `slot` rotates the shift register. */
#if KF_PIXEL_VECTOR > 1
#include "knobfusion/backend/opencl/kernels/icp_vector.h"
#endif

KF_FN void accumulate(float sums[KF_SHIFT_REGISTER][KF_ICP_TERMS], const float* t, int slot) {
#if KF_HESSIAN_SUMTYPE == 0
  for (int k = 0; k < 21; ++k) sums[0][KF_H + k] += t[KF_H + k];
#elif KF_HESSIAN_SUMTYPE == 1
  KF_UNROLL(21)
  for (int k = 0; k < 21; ++k) sums[0][KF_H + k] += t[KF_H + k];
#else
  KF_UNROLL(21)
  for (int k = 0; k < 21; ++k) sums[slot][KF_H + k] += t[KF_H + k];
#endif
#if KF_NABLA_SUMTYPE == 0
  for (int k = 21; k < KF_ICP_TERMS; ++k) sums[0][k] += t[k];
#elif KF_NABLA_SUMTYPE == 1
  KF_UNROLL(9)
  for (int k = 21; k < KF_ICP_TERMS; ++k) sums[0][k] += t[k];
#else
  KF_UNROLL(9)
  for (int k = 21; k < KF_ICP_TERMS; ++k) sums[slot][k] += t[k];
#endif
}

/* Collapses the shift register and writes this work-item's (KF_USE_WI = 0) or, reduced in
 * local memory, its group's partial (scratch: KF_WG_SIZE * KF_ICP_TERMS floats). */
KF_FN void write_partials(float sums[KF_SHIFT_REGISTER][KF_ICP_TERMS], __local float* scratch,
                          __global float* partials) {
  for (int s = 1; s < KF_SHIFT_REGISTER; ++s)
    for (int k = 0; k < KF_ICP_TERMS; ++k) sums[0][k] += sums[s][k];
#if KF_USE_WI
  const int lid = (int)get_local_id(0);
  for (int k = 0; k < KF_ICP_TERMS; ++k) scratch[lid * KF_ICP_TERMS + k] = sums[0][k];
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int stride = KF_WG_SIZE / 2; stride > 0; stride /= 2) {
    if (lid < stride)
      for (int k = 0; k < KF_ICP_TERMS; ++k)
        scratch[lid * KF_ICP_TERMS + k] += scratch[(lid + stride) * KF_ICP_TERMS + k];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0)
    for (int k = 0; k < KF_ICP_TERMS; ++k)
      partials[get_group_id(0) * KF_ICP_TERMS + k] = scratch[k];
#else
  (void)scratch;
  for (int k = 0; k < KF_ICP_TERMS; ++k) partials[k] = sums[0][k];
#endif
}

#if KF_USE_WI
#define KF_ICP_ATTRS KF_ATTR_WG_SIZE(KF_WG_SIZE)
#else
#define KF_ICP_ATTRS KF_ATTR_SINGLE_WI
#endif

/* Launch: KF_USE_WI = 0: global 1, local 1 (one partial); 1: global groups * KF_WG_SIZE,
 * local KF_WG_SIZE (one partial per group). partials holds KF_ICP_TERMS floats per partial. */
__kernel KF_ICP_ATTRS void icp_terms(__global const float* depth,
                                     __global const float4* depth_normals, int use_normals,
                                     kf_intrinsics K, kf_pose T_W_C, kf_pose T_V_W,
                                     kf_intrinsics K_V, __global const kf_float4* model_points,
                                     __global const kf_float4* model_normals, kf_icp_params params,
                                     float huber_delta, int rotation_only,
                                     __global float* partials) {
  params.interpolate_points = KF_POINT_INTERPOLATION;
  params.interpolate_normals = KF_NORMAL_INTERPOLATION;
  float sums[KF_SHIFT_REGISTER][KF_ICP_TERMS];
  for (int s = 0; s < KF_SHIFT_REGISTER; ++s)
    for (int k = 0; k < KF_ICP_TERMS; ++k) sums[s][k] = 0.0f;
  float t[KF_ICP_TERMS];
  int slot = 0;
#if KF_USE_WI
  const int gid = (int)get_global_id(0), gsize = (int)get_global_size(0);
#else
  const int gid = 0, gsize = 1;
#endif
#if KF_PIXEL_VECTOR > 1
  {
    kf_vfloat vsums[KF_ICP_TERMS];
    for (int k = 0; k < KF_ICP_TERMS; ++k) vsums[k] = 0.0f;
    const int n = K.width * K.height;
    for (int p0 = gid * KF_VW; p0 < n; p0 += gsize * KF_VW)
      pixel_terms_vector(p0, n, depth, depth_normals, use_normals, K, T_W_C, T_V_W, K_V,
                         model_points, model_normals, params, huber_delta, rotation_only, vsums);
    (void)t;
    (void)slot;
    for (int k = 0; k < KF_ICP_TERMS; ++k) {
      float lanes[KF_VW];
      KF_VSTORE(vsums[k], 0, lanes);
      for (int l = 0; l < KF_VW; ++l) sums[0][k] += lanes[l];
    }
  }
#else
#if KF_FLATTEN_LOOP
  for (int p = gid; p < K.width * K.height; p += gsize) {
    const int x = p % K.width, y = p / K.width;
#else
  for (int y = gid; y < K.height; y += gsize)
    for (int x = 0; x < K.width; ++x) {
#endif
    if (pixel_terms(x, y, depth, depth_normals, use_normals, K, T_W_C, T_V_W, K_V, model_points,
                    model_normals, params, huber_delta, rotation_only, t)) {
      accumulate(sums, t, slot);
      slot = slot + 1 == KF_SHIFT_REGISTER ? 0 : slot + 1;
    }
  }
#endif
#if KF_USE_WI
  __local float scratch[KF_WG_SIZE * KF_ICP_TERMS];
#else
  __local float* scratch = 0;
#endif
  write_partials(sums, scratch, partials);
}

/* One pixel's photometric terms into t[30] (weight 1); returns 0 when the pixel has none. */
KF_FN int photometric_pixel_terms(int x, int y, __global const float* depth,
                                  __global const float* intensity, kf_intrinsics K, kf_pose T_W_C,
                                  kf_pose T_V_W, kf_intrinsics K_V,
                                  __global const float* intensity_V, __global const float* grad_x_V,
                                  __global const float* grad_y_V, kf_photometric_params params,
                                  float* t) {
  const float d = depth[x + y * K.width];
  if (!(d > 0.0f)) return 0;
  float J[6], r;
  if (!kf_photometric_term(kf_backproject(K, (float)x, (float)y, d), intensity[x + y * K.width],
                           T_W_C, T_V_W, K_V, intensity_V, grad_x_V, grad_y_V, params, J, &r))
    return 0;
  store_terms(J, r, 1.0f, 0, t);
  return 1;
}

/* Launch as icp_terms. */
__kernel KF_ICP_ATTRS void photometric_terms(
    __global const float* depth, __global const float* intensity, kf_intrinsics K, kf_pose T_W_C,
    kf_pose T_V_W, kf_intrinsics K_V, __global const float* intensity_V,
    __global const float* grad_x_V, __global const float* grad_y_V, kf_photometric_params params,
    __global float* partials) {
  float sums[KF_SHIFT_REGISTER][KF_ICP_TERMS];
  for (int s = 0; s < KF_SHIFT_REGISTER; ++s)
    for (int k = 0; k < KF_ICP_TERMS; ++k) sums[s][k] = 0.0f;
  float t[KF_ICP_TERMS];
  int slot = 0;
#if KF_USE_WI
  const int gid = (int)get_global_id(0), gsize = (int)get_global_size(0);
#else
  const int gid = 0, gsize = 1;
#endif
#if KF_FLATTEN_LOOP
  for (int p = gid; p < K.width * K.height; p += gsize) {
    const int x = p % K.width, y = p / K.width;
#else
  for (int y = gid; y < K.height; y += gsize)
    for (int x = 0; x < K.width; ++x) {
#endif
    if (photometric_pixel_terms(x, y, depth, intensity, K, T_W_C, T_V_W, K_V, intensity_V, grad_x_V,
                                grad_y_V, params, t)) {
      accumulate(sums, t, slot);
      slot = slot + 1 == KF_SHIFT_REGISTER ? 0 : slot + 1;
    }
  }
#if KF_USE_WI
  __local float scratch[KF_WG_SIZE * KF_ICP_TERMS];
#else
  __local float* scratch = 0;
#endif
  write_partials(sums, scratch, partials);
}
