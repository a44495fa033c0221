/* The per-voxel body of Depth Fusion and Combined: where the voxel's centre projects, whether
 * the measured depth updates it, and the update (shared/tsdf_update.h, the CPU backend's very
 * functions). KF_DEPTH_SPACE is __local with DepthLocal, else __global. */
#ifndef KF_FUSION_VOXEL_H
#define KF_FUSION_VOXEL_H

#include "knobfusion/backend/opencl/kernels/image_size.h"
#include "knobfusion/backend/opencl/kernels/kernel_common.h"
#include "knobfusion/shared/hashing.h"
#include "knobfusion/shared/tsdf_update.h"

#if KF_DEPTH_LOCAL
#define KF_DEPTH_SPACE __local
#else
#define KF_DEPTH_SPACE __global
#endif

/* The pixel whose depth updates voxel (vx, vy, vz), with eta = depth - z; -1 when none. */
KF_FN int kf_observe_voxel(KF_DEPTH_SPACE const float* depth, kf_intrinsics K, kf_pose T_C_W,
                           kf_map_params params, int vx, int vy, int vz, float* eta, float* z_out) {
  const kf_float3 p_W = kf_f3((float)vx * params.voxel_size_m, (float)vy * params.voxel_size_m,
                              (float)vz * params.voxel_size_m);
  float z_C;
  const int pixel = kf_voxel_pixel(K, T_C_W, p_W, &z_C);
  if (pixel < 0) return -1;
  const float d = depth[pixel];
  if (!kf_tsdf_accepts(d, z_C, params.mu_m)) return -1;
  *eta = d - z_C;
  *z_out = z_C;
  return pixel;
}

/* Copies the whole depth image into local memory, all work-items of the group helping. */
KF_FN void kf_load_depth_local(__global const float* depth, __local float* depth_local, int n) {
  for (int i = (int)get_local_id(0); i < n; i += (int)get_local_size(0)) depth_local[i] = depth[i];
  barrier(CLK_LOCAL_MEM_FENCE);
}

#endif /* KF_FUSION_VOXEL_H */
