/* VoxelVector (ours): one work-item updates KF_VOXEL_VECTOR consecutive voxels of a block (one
 * x-row of 8, or two rows of 16) with OpenCL vector types, instead of leaving the
 * vectorisation to the device compiler. PoCL's LLVM vectorises neither the voxel loop nor the
 * work-item loop of the scalar forms (the pose and projection arithmetic is SLP-packed into
 * float2 first, which the loop vectoriser cannot widen); a float16 form becomes AVX-512 code
 * directly. Each lane does exactly the scalar operations of shared/tsdf_update.h in the same
 * order (FP_CONTRACT off, correctly rounded division), so the voxels are the scalar forms' to
 * the bit; the depth image is gathered lane by lane. The voxel layout {short sdf; uchar w;
 * uchar pad} is read as one little-endian uint: sdf in the low 16 bits, w in the next 8. */
#ifndef KF_FUSION_VECTOR_H
#define KF_FUSION_VECTOR_H

#ifndef __ENDIAN_LITTLE__
#error "VoxelVector reads voxels as little-endian uints; this device is big-endian"
#endif

#define KF_VW KF_VOXEL_VECTOR
#include "knobfusion/backend/opencl/kernels/vector_lanes.h"

/* Voxels i0 .. i0 + KF_VOXEL_VECTOR - 1 of the block at voxel origin (vx0, vy0, vz0), updated in
 * place. Lanes the depth does not update keep their voxel (a select; the work-item owns the
 * block). The per-lane extras of the including kernel (KF_AFTER_UPDATE, colour) run for the
 * updated lanes only. */
KF_FN void fuse_voxels_vector(KF_BLOCK_SPACE kf_voxel* block, int i0, int vx0, int vy0, int vz0,
                              KF_DEPTH_SPACE const float* depth, kf_intrinsics K, kf_pose T_C_W,
                              kf_map_params params, __global const uchar* color,
                              __global kf_voxel_rgb* colors, int color_base, int slot,
                              KF_KEYS_SPACE kf_ulong* keys) {
  const kf_vint i = i0 + KF_VLANES;
  const float voxel_m = params.voxel_size_m;
  /* kf_observe_voxel: p_W = (float)(v0 + xyz) * voxel, then kf_pose_apply row by row. */
  const kf_vfloat3 p_C =
      kf_vpose_apply(T_C_W, kf_v3(KF_VCONVERT_FLOAT(vx0 + (i & 7)) * voxel_m,
                                  KF_VCONVERT_FLOAT(vy0 + ((i >> 3) & 7)) * voxel_m,
                                  KF_VCONVERT_FLOAT(vz0 + (i >> 6)) * voxel_m));
  const kf_vfloat cx = p_C.x, cy = p_C.y, cz = p_C.z;
  /* kf_voxel_pixel (kf_project, kf_pixel_inside) without a branch: the conversions see 0
   * where the voxel falls outside the image. */
  const kf_vfloat inv_z = 1.0f / cz;
  const kf_vfloat u = K.fx * cx * inv_z + K.cx;
  const kf_vfloat v = K.fy * cy * inv_z + K.cy;
  const kf_vint outside = (cz <= 0.0f) | (u < 1.0f) | (u > (float)(K.width - 2)) | (v < 1.0f) |
                          (v > (float)(K.height - 2));
  const kf_vfloat u_in = select(u, (kf_vfloat)0.0f, outside);
  const kf_vfloat v_in = select(v, (kf_vfloat)0.0f, outside);
  const kf_vint pixel = select(
      KF_VCONVERT_INT(u_in + 0.5f) + KF_VCONVERT_INT(v_in + 0.5f) * K.width, (kf_vint)0, outside);
  kf_vfloat d;
  KF_VGATHER(d, depth, pixel);
  /* kf_tsdf_accepts */
  const kf_vfloat eta = d - cz;
  const kf_vint accept = ~outside & (d > 0.0f) & (eta >= -params.mu_m);
  /* kf_tsdf_update on the raw voxels */
  KF_BLOCK_SPACE uint* raw_block = (KF_BLOCK_SPACE uint*)block;
  const kf_vuint raw = KF_VLOAD(0, raw_block + i0);
  const kf_vfloat old_sdf = KF_VCONVERT_FLOAT(KF_VAS_INT(raw << 16) >> 16) * (1.0f / KF_SDF_SCALE);
  const kf_vint old_w_int = KF_VAS_INT((raw >> 16) & 0xffu);
  const kf_vfloat old_w = KF_VCONVERT_FLOAT(old_w_int);
  const kf_vfloat new_f = fmin((kf_vfloat)1.0f, eta / params.mu_m);
  const kf_vfloat fused = (old_w * old_sdf + new_f) / (old_w + 1.0f);
  const kf_vfloat scaled = fused * KF_SDF_SCALE;
  const kf_vint sdf = KF_VCONVERT_INT(select(scaled - 0.5f, scaled + 0.5f, scaled >= 0.0f));
  const kf_vint w = min(old_w_int + 1, params.max_weight);
  const kf_vuint updated =
      (raw & 0xff000000u) | (KF_VAS_UINT(w & 0xff) << 16) | (KF_VAS_UINT(sdf) & 0xffffu);
  KF_VSTORE(select(raw, updated, KF_VAS_UINT(accept)), 0, raw_block + i0);
#if KF_VOXEL_VECTOR_EXTRAS
  /* The per-lane extras, only where a lane has one: the projection-map key wants |eta| <= mu,
   * colour |eta| < mu / 2 (kf_combined_candidate, kf_color_update). Lanes through private
   * arrays (portable lane access). */
  const kf_vint near_surface = accept & (fabs(eta) <= params.mu_m);
  if (any(near_surface)) {
    int near_l[KF_VOXEL_VECTOR], pixel_l[KF_VOXEL_VECTOR], sdf_l[KF_VOXEL_VECTOR];
    float eta_l[KF_VOXEL_VECTOR];
    KF_VSTORE(near_surface, 0, near_l);
    KF_VSTORE(pixel, 0, pixel_l);
    KF_VSTORE(sdf, 0, sdf_l);
    KF_VSTORE(eta, 0, eta_l);
    for (int l = 0; l < KF_VOXEL_VECTOR; ++l) {
      if (!near_l[l]) continue;
      KF_AFTER_UPDATE(keys, pixel_l[l], eta_l[l], (short)sdf_l[l], slot, i0 + l);
#if KF_WITH_COLOR
      fuse_voxel_color(colors, color_base + i0 + l, color, pixel_l[l], eta_l[l], params);
#endif
    }
  }
#else
  (void)color;
  (void)colors;
  (void)color_base;
  (void)slot;
  (void)keys;
#endif
}

#endif /* KF_FUSION_VECTOR_H */
