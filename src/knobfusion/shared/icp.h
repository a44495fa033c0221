/* The per-pixel term of point-to-plane ICP with projective data association (KinectFusion,
 * Newcombe et al. 2011, eqs. 16-18; InfiniTAM v2's computePerPointGH_Depth). Each backend
 * reduces the terms its own way; only this function is shared.
 *
 * With the estimate T_W_C and a small update in the camera frame, T_W_C exp(xi),
 * xi = (v, w) (translation, rotation), the error of depth point p_C against its model match
 * (q_W, n_W) is
 *   e(xi) = n_W^T (T_W_C exp(xi) p_C - q_W) ~= r + J xi,
 *   r = n_W^T (T_W_C p_C - q_W),   J = [n_C^T, (p_C x n_C)^T],   n_C = R_W_C^T n_W.
 * The camera-frame update makes rotation-only iterations turn about the camera centre (a
 * world-frame one would turn about the world origin and drag the camera along). */
#ifndef KF_SHARED_ICP_H
#define KF_SHARED_ICP_H

#include "knobfusion/shared/projection.h"
#include "knobfusion/shared/types.h"

KF_FN kf_float3 kf_xyz(kf_float4 v) {
  return kf_f3(v.x, v.y, v.z);
}

/* Bilinear lookup of a map at (u, v); 0 when any of the 4 samples is invalid. */
KF_FN int kf_sample_bilinear(KF_GLOBAL const kf_float4* map, int width, float u, float v,
                             kf_float3* out) {
  const int x0 = (int)KF_FLOOR(u), y0 = (int)KF_FLOOR(v);
  const float ax = u - (float)x0, ay = v - (float)y0;
  const kf_float4 a = map[x0 + y0 * width], b = map[x0 + 1 + y0 * width];
  const kf_float4 c = map[x0 + (y0 + 1) * width], d = map[x0 + 1 + (y0 + 1) * width];
  if (a.w <= 0.0f || b.w <= 0.0f || c.w <= 0.0f || d.w <= 0.0f) return 0;
  const float wa = (1.0f - ax) * (1.0f - ay), wb = ax * (1.0f - ay);
  const float wc = (1.0f - ax) * ay, wd = ax * ay;
  *out = kf_f3(wa * a.x + wb * b.x + wc * c.x + wd * d.x, wa * a.y + wb * b.y + wc * c.y + wd * d.y,
               wa * a.z + wb * b.z + wc * c.z + wd * d.z);
  return 1;
}

KF_FN int kf_sample_nearest(KF_GLOBAL const kf_float4* map, int width, float u, float v,
                            kf_float3* out) {
  const kf_float4 s = map[(int)(u + 0.5f) + (int)(v + 0.5f) * width];
  if (s.w <= 0.0f) return 0;
  *out = kf_xyz(s);
  return 1;
}

/* Robust kernels of the per-point weight (iteratively reweighted least squares). */
#define KF_ICP_ROBUST_NONE 0  /* plain least squares (InfiniTAM v2) */
#define KF_ICP_ROBUST_HUBER 1 /* w = 1 inside +-c, c / |r| outside */
#define KF_ICP_ROBUST_TUKEY 2 /* w = (1 - (r / c)^2)^2 inside +-c, 0 (rejected) outside */

/* C++ gives the appended fields of kf_icp_params their "off" defaults, so an initialiser list
 * written for the first four fields stays complete (no missing-field warning) and keeps the
 * original behaviour; C and OpenCL C see plain members of the same layout. */
#ifdef __cplusplus
#define KF_ICP_OFF = 0
#else
#define KF_ICP_OFF
#endif

/* Settings of one ICP pass (one pyramid level and iteration kind). Fields after the first four
 * were appended later; 0 means "off" for each of them. */
typedef struct {
  float dist_sq_threshold_m2;      /* gate on |p_W - q_W|^2 */
  float min_normal_cos;            /* gate on the angle between model and depth normals; -2 = off */
  int interpolate_points;          /* paper: PointInterpolation */
  int interpolate_normals;         /* paper: NormalInterpolation (a no-op in its release) */
  int robust_kernel KF_ICP_OFF;    /* KF_ICP_ROBUST_* */
  float robust_scale_m KF_ICP_OFF; /* the kernel's c (<= 0: kernel off) */
  /* Depth weighting (InfiniTAM v3's extended tracker): w *= (1 - (z - near) / (far - near))^2,
   * clamped to [0, 1]; Kinect depth noise grows with z^2, so near readings are trusted more.
   * far <= near: off. */
  float depth_weight_near_m KF_ICP_OFF;
  float depth_weight_far_m KF_ICP_OFF;
  /* Inverse-variance weight of the Kinect's axial noise, w *= min(1, (sigma(ref) / sigma(z))^2)
   * with kf_kinect_axial_sigma; the reference depth ref (> 0) gets weight 1. 0: off. */
  float noise_ref_depth_m KF_ICP_OFF;
} kf_icp_params;

/* Axial (depth) noise of a Kinect v1 reading at depth z, in metres (Nguyen, Izadi, Lovell,
 * "Modeling Kinect Sensor Noise for Improved 3D Reconstruction and Tracking", 3DIMPVT 2012):
 * sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2. */
KF_FN float kf_kinect_axial_sigma(float z_m) {
  const float d = z_m - 0.4f;
  return 0.0012f + 0.0019f * d * d;
}

/* Huber weight of residual r (IRLS): 1 inside +-delta, delta / |r| outside; delta <= 0 turns
 * robust weighting off (InfiniTAM v2's plain least squares). */
KF_FN float kf_huber_weight(float r, float delta) {
  const float a = KF_FABS(r);
  return (delta <= 0.0f || a <= delta) ? 1.0f : delta / a;
}

/* Tukey's biweight: (1 - (r / c)^2)^2 inside +-c, 0 outside; c <= 0: 1. */
KF_FN float kf_tukey_weight(float r, float c) {
  if (c <= 0.0f) return 1.0f;
  const float t = r / c;
  if (t * t >= 1.0f) return 0.0f;
  const float s = 1.0f - t * t;
  return s * s;
}

/* Whether kf_icp_point_weight can be below 1 for these params (any of its weights is on). */
KF_FN int kf_icp_has_point_weights(kf_icp_params params) {
  return params.robust_kernel != KF_ICP_ROBUST_NONE ||
         params.depth_weight_far_m > params.depth_weight_near_m || params.noise_ref_depth_m > 0.0f;
}

/* The weight of a match with residual r at camera depth z (the product of the robust and the
 * depth weight), in [0, 1]. */
KF_FN float kf_icp_point_weight(kf_icp_params params, float r, float depth_m) {
  float w = 1.0f;
  if (params.robust_kernel == KF_ICP_ROBUST_HUBER) w = kf_huber_weight(r, params.robust_scale_m);
  if (params.robust_kernel == KF_ICP_ROBUST_TUKEY) w = kf_tukey_weight(r, params.robust_scale_m);
  if (params.depth_weight_far_m > params.depth_weight_near_m) {
    const float s = (depth_m - params.depth_weight_near_m) /
                    (params.depth_weight_far_m - params.depth_weight_near_m);
    const float d = 1.0f - KF_FMIN(KF_FMAX(s, 0.0f), 1.0f);
    w *= d * d;
  }
  if (params.noise_ref_depth_m > 0.0f) {
    const float ratio =
        kf_kinect_axial_sigma(params.noise_ref_depth_m) / kf_kinect_axial_sigma(depth_m);
    w *= KF_FMIN(ratio * ratio, 1.0f);
  }
  return w;
}

/* The term of depth point p_C (camera frame of the frame being tracked), with its normal
 * n_C (w <= 0: unknown, normal gate skipped). The model maps were cast from view V
 * (T_V_W = its inverse pose, K_V its intrinsics). Returns 1 and writes J[6] and r when the
 * point has an accepted match. The weight w of kf_icp_point_weight is folded in as
 * sqrt(w) J and sqrt(w) r, so a reduction of w' J^T J, w' J^T r and w' r^2 (w' = 1, or the
 * backend's own Huber weight) yields the weighted system sum w J^T J, sum w J^T r, sum w r^2
 * without knowing the weights; a match of weight 0 is rejected (returns 0). */
KF_FN int kf_icp_point_term(kf_float3 p_C, kf_float4 n_C, kf_pose T_W_C, kf_pose T_V_W,
                            kf_intrinsics K_V, KF_GLOBAL const kf_float4* model_points_W,
                            KF_GLOBAL const kf_float4* model_normals_W, kf_icp_params params,
                            float* J, float* r) {
  const kf_float3 p_W = kf_pose_apply(T_W_C, p_C);
  const kf_float3 p_V = kf_pose_apply(T_V_W, p_W);
  float u, v;
  if (!kf_project(K_V, p_V, &u, &v)) return 0;
  /* Keep the 2x2 bilinear footprint inside the map; written so that a NaN (from a non-finite
   * pose) fails it too, before it can become an index. */
  if (!(u >= 0.0f && v >= 0.0f && u <= (float)(K_V.width - 2) && v <= (float)(K_V.height - 2)))
    return 0;
  kf_float3 q_W, n_W;
  const int have_q = params.interpolate_points
                         ? kf_sample_bilinear(model_points_W, K_V.width, u, v, &q_W)
                         : kf_sample_nearest(model_points_W, K_V.width, u, v, &q_W);
  if (!have_q) return 0;
  const int have_n = params.interpolate_normals
                         ? kf_sample_bilinear(model_normals_W, K_V.width, u, v, &n_W)
                         : kf_sample_nearest(model_normals_W, K_V.width, u, v, &n_W);
  if (!have_n) return 0;
  if (params.interpolate_normals) n_W = kf_normalize3(n_W);
  const kf_float3 diff = kf_sub3(p_W, q_W);
  if (kf_dot3(diff, diff) > params.dist_sq_threshold_m2) return 0;
  if (n_C.w > 0.0f && params.min_normal_cos > -1.5f) {
    const kf_float3 n_C_W = kf_pose_rotate(T_W_C, kf_xyz(n_C));
    if (kf_dot3(n_C_W, n_W) < params.min_normal_cos) return 0;
  }
  /* n_C = R^T n_W: the rows of R are the columns of R^T. */
  const kf_float3 n_Cm = kf_f3(T_W_C.m[0] * n_W.x + T_W_C.m[4] * n_W.y + T_W_C.m[8] * n_W.z,
                               T_W_C.m[1] * n_W.x + T_W_C.m[5] * n_W.y + T_W_C.m[9] * n_W.z,
                               T_W_C.m[2] * n_W.x + T_W_C.m[6] * n_W.y + T_W_C.m[10] * n_W.z);
  kf_point_update_jacobian(p_C, n_Cm, J);
  *r = kf_dot3(n_W, diff);
  const float w = kf_icp_point_weight(params, *r, p_C.z);
  if (w <= 0.0f) return 0;
  if (w < 1.0f) {
    const float s = KF_SQRT(w);
    for (int i = 0; i < 6; ++i) J[i] *= s;
    *r *= s;
  }
  return 1;
}

#endif /* KF_SHARED_ICP_H */
