/* Pinhole projection with the conventions of the whole system: camera x right, y down,
 * z forward; pixel centres at integer coordinates. */
#ifndef KF_SHARED_PROJECTION_H
#define KF_SHARED_PROJECTION_H

#include "knobfusion/shared/types.h"

/* Projects p_C; returns 0 when it is behind the camera. */
KF_FN int kf_project(kf_intrinsics K, kf_float3 p_C, float* u, float* v) {
  if (p_C.z <= 0.0f) return 0;
  const float inv_z = 1.0f / p_C.z;
  *u = K.fx * p_C.x * inv_z + K.cx;
  *v = K.fy * p_C.y * inv_z + K.cy;
  return 1;
}

KF_FN kf_float3 kf_backproject(kf_intrinsics K, float u, float v, float depth_m) {
  return kf_f3((u - K.cx) / K.fx * depth_m, (v - K.cy) / K.fy * depth_m, depth_m);
}

/* Nearest pixel of (u, v) when it lies at least one pixel inside the border (InfiniTAM's test,
 * which keeps a margin for the later neighbour reads); -1 otherwise. */
KF_FN int kf_pixel_inside(kf_intrinsics K, float u, float v) {
  if (u < 1.0f || u > (float)(K.width - 2) || v < 1.0f || v > (float)(K.height - 2)) return -1;
  return (int)(u + 0.5f) + (int)(v + 0.5f) * K.width;
}

/* The Jacobian of a residual whose change under the camera-frame update xi = (v, w) of the
 * point p_C is a^T (v + w x p_C): J = [a, p_C x a] (the ICP and photometric terms). */
KF_FN void kf_point_update_jacobian(kf_float3 p_C, kf_float3 a, float* J) {
  J[0] = a.x;
  J[1] = a.y;
  J[2] = a.z;
  J[3] = p_C.y * a.z - p_C.z * a.y;
  J[4] = p_C.z * a.x - p_C.x * a.z;
  J[5] = p_C.x * a.y - p_C.y * a.x;
}

#endif /* KF_SHARED_PROJECTION_H */
