/* The per-pixel photometric term of RGB-D alignment (Kerl, Sturm, Cremers, "Robust Odometry
 * Estimation for RGB-D Cameras", ICRA 2013; the colour term of Whelan et al., ElasticFusion,
 * RSS 2015, eq. 7), in the parameterisation of shared/icp.h so that both systems add up.
 *
 * A point p_C of the current frame (from its depth), of intensity I_C at its pixel, is moved by
 * the estimate T_W_C exp(xi) (xi = (v, w) in the current camera frame) into a reference view V
 * (the previous frame, or the model ray cast from the previous pose) and compared with the
 * reference intensity there:
 *   r(xi) = I_V(pi(p_V)) - I_C,   p_V = T_V_W T_W_C exp(xi) p_C,
 *   J = grad I_V(pi(p_V))^T dpi/dp(p_V) R_V_C [I | -[p_C]x]  =  [a^T, (p_C x a)^T],
 *   a = R_V_C^T g,  g = dpi/dp(p_V)^T grad I_V = (gx fx / z, gy fy / z, -(gx fx x + gy fy y) /
 * z^2), the same form as the ICP term with the model normal n_C replaced by a. */
#ifndef KF_SHARED_PHOTOMETRIC_H
#define KF_SHARED_PHOTOMETRIC_H

#include "knobfusion/shared/icp.h" /* kf_huber_weight */
#include "knobfusion/shared/projection.h"
#include "knobfusion/shared/types.h"

/* Settings of one photometric pass. */
typedef struct {
  float max_abs_residual; /* a larger intensity difference is an outlier (occlusion, glare) */
  float min_gradient_sq;  /* |grad I_V|^2 below this carries no information: no term */
  float huber_delta; /* Huber scale of the residual (IRLS weight, kf_huber_weight); <= 0: off */
} kf_photometric_params;

/* Bilinear lookup of a scalar image at (u, v) (gradient images are signed: no validity test). */
KF_FN float kf_bilinear_scalar(KF_GLOBAL const float* image, int width, float u, float v) {
  const int x0 = (int)KF_FLOOR(u), y0 = (int)KF_FLOOR(v);
  const float ax = u - (float)x0, ay = v - (float)y0;
  const float a = image[x0 + y0 * width], b = image[x0 + 1 + y0 * width];
  const float c = image[x0 + (y0 + 1) * width], d = image[x0 + 1 + (y0 + 1) * width];
  return (1.0f - ay) * ((1.0f - ax) * a + ax * b) + ay * ((1.0f - ax) * c + ax * d);
}

/* The same for an intensity image, which marks pixels without intensity (e.g. where the model
 * has no surface) by -1: 0 when any of the 4 samples is negative. */
KF_FN int kf_sample_intensity(KF_GLOBAL const float* image, int width, float u, float v,
                              float* out) {
  const int x0 = (int)KF_FLOOR(u), y0 = (int)KF_FLOOR(v);
  if (image[x0 + y0 * width] < 0.0f || image[x0 + 1 + y0 * width] < 0.0f ||
      image[x0 + (y0 + 1) * width] < 0.0f || image[x0 + 1 + (y0 + 1) * width] < 0.0f)
    return 0;
  *out = kf_bilinear_scalar(image, width, u, v);
  return 1;
}

/* The term of point p_C (intensity_C >= 0) against the reference view V (its inverse pose
 * T_V_W, intrinsics K_V, intensity and gradient images of K_V's size). Returns 1 and writes
 * J[6] and r when the point projects inside V onto valid intensity with enough gradient and
 * the residual is not an outlier. The Huber weight w of the residual is folded in as sqrt(w) J
 * and sqrt(w) r, as kf_icp_point_term folds its weights: a plain sum of the terms is the
 * weighted system. */
KF_FN int kf_photometric_term(kf_float3 p_C, float intensity_C, kf_pose T_W_C, kf_pose T_V_W,
                              kf_intrinsics K_V, KF_GLOBAL const float* intensity_V,
                              KF_GLOBAL const float* grad_x_V, KF_GLOBAL const float* grad_y_V,
                              kf_photometric_params params, float* J, float* r) {
  if (!(intensity_C >= 0.0f)) return 0;
  const kf_float3 p_V = kf_pose_apply(T_V_W, kf_pose_apply(T_W_C, p_C));
  float u, v;
  if (!kf_project(K_V, p_V, &u, &v)) return 0;
  /* The 2x2 footprint inside the image; a NaN fails the test before it becomes an index. */
  if (!(u >= 0.0f && v >= 0.0f && u <= (float)(K_V.width - 2) && v <= (float)(K_V.height - 2)))
    return 0;
  float intensity_V_at;
  if (!kf_sample_intensity(intensity_V, K_V.width, u, v, &intensity_V_at)) return 0;
  const float gx = kf_bilinear_scalar(grad_x_V, K_V.width, u, v);
  const float gy = kf_bilinear_scalar(grad_y_V, K_V.width, u, v);
  if (gx * gx + gy * gy < params.min_gradient_sq) return 0;
  const float residual = intensity_V_at - intensity_C;
  if (KF_FABS(residual) > params.max_abs_residual) return 0;
  const float inv_z = 1.0f / p_V.z;
  const kf_float3 g = kf_f3(gx * K_V.fx * inv_z, gy * K_V.fy * inv_z,
                            -(gx * K_V.fx * p_V.x + gy * K_V.fy * p_V.y) * inv_z * inv_z);
  /* a = R_V_C^T g = R_W_C^T (R_V_W^T g): the columns of each R are the rows of its R^T. */
  const kf_float3 g_W = kf_f3(T_V_W.m[0] * g.x + T_V_W.m[4] * g.y + T_V_W.m[8] * g.z,
                              T_V_W.m[1] * g.x + T_V_W.m[5] * g.y + T_V_W.m[9] * g.z,
                              T_V_W.m[2] * g.x + T_V_W.m[6] * g.y + T_V_W.m[10] * g.z);
  const kf_float3 a = kf_f3(T_W_C.m[0] * g_W.x + T_W_C.m[4] * g_W.y + T_W_C.m[8] * g_W.z,
                            T_W_C.m[1] * g_W.x + T_W_C.m[5] * g_W.y + T_W_C.m[9] * g_W.z,
                            T_W_C.m[2] * g_W.x + T_W_C.m[6] * g_W.y + T_W_C.m[10] * g_W.z);
  kf_point_update_jacobian(p_C, a, J);
  *r = residual;
  const float w = kf_huber_weight(residual, params.huber_delta);
  if (w < 1.0f) {
    const float s = KF_SQRT(w);
    for (int i = 0; i < 6; ++i) J[i] *= s;
    *r *= s;
  }
  return 1;
}

#endif /* KF_SHARED_PHOTOMETRIC_H */
