/* The colour image of an RGB-D frame is not captured at the depth's instant (the Kinect v1's
 * two streams run free: TUM's colour lags or leads its depth by up to 17 ms). Resampling it at
 * the depth's instant needs, per depth pixel, where the colour camera saw that pixel's point. */
#ifndef KF_SHARED_COLOR_TIME_H
#define KF_SHARED_COLOR_TIME_H

#include "knobfusion/shared/projection.h"
#include "knobfusion/shared/types.h"

/* The colour image's coordinates (u_c, v_c) of the point that a depth pixel measured at
 * depth_m, the pixel given by its normalised ray (ray_x, ray_y) = ((u - cx) / fx, (v - cy) / fy)
 * (a row's and a column's constant): moved into the colour camera at its own instant by T_Cc_D
 * (the depth camera's frame at the depth's instant into the colour camera's at the colour's)
 * and projected with the same intrinsics K (the depth is registered to the colour camera).
 * Returns 0 when the point is behind the colour camera. */
KF_FN int kf_color_source_pixel(kf_intrinsics K, kf_pose T_Cc_D, float ray_x, float ray_y,
                                float depth_m, float* u_c, float* v_c) {
  const kf_float3 p_D = kf_f3(ray_x * depth_m, ray_y * depth_m, depth_m);
  return kf_project(K, kf_pose_apply(T_Cc_D, p_D), u_c, v_c);
}

#endif /* KF_SHARED_COLOR_TIME_H */
