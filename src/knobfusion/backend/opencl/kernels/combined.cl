/* The Combined kernel (the paper's Algorithm 1 and Section IV-C): Depth Fusion that also
 * keeps, per pixel, the voxel of smallest |sdf| that projects there (shared/combined.h), then
 * resolves those keys to the view's point map. Knobs: those of Depth Fusion, inherited by
 * knobs/spaces/combined.json (voxel_cache and xyz_flat, the paper's CSV names, arrive as
 * KF_CACHE_VOXELS and KF_XYZ_LOOP_FLAT; branch_pos, compute_units and simd are fixed) plus
 *   KF_SDF_LOCAL  the projection map in local memory (one work-group: entryid_loop = loop)
 *   KF_SDF_RACE   0 atomic minimum of 64-bit keys (race-free), 1 unsynchronised
 *                 compare-and-store as in the paper, where parallel voxels may race
 *   KF_VOXEL_VECTOR as Depth Fusion's (fusion_vector.h) */
#if !KF_SDF_RACE
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable
#endif

#include "knobfusion/shared/combined.h"

#if KF_SDF_LOCAL
#define KF_KEYS_SPACE __local
#else
#define KF_KEYS_SPACE __global
#endif

#if KF_SDF_RACE
#define KF_KEEP_MIN(keys, pixel, key)                 \
  do {                                                \
    if ((key) < (keys)[pixel]) (keys)[pixel] = (key); \
  } while (0)
#else
#define KF_KEEP_MIN(keys, pixel, key) \
  atom_min((volatile KF_KEYS_SPACE kf_ulong*)&(keys)[pixel], (key))
#endif

#define KF_AFTER_UPDATE(keys, pixel, eta, sdf, slot, index)                                   \
  do {                                                                                        \
    if (kf_combined_candidate((eta), params.mu_m)) {                                          \
      const kf_ulong key_ = kf_combined_key((sdf), kf_combined_voxel_id_of((slot), (index))); \
      KF_KEEP_MIN(keys, pixel, key_);                                                         \
    }                                                                                         \
  } while (0)

#define KF_VOXEL_VECTOR_EXTRAS 1 /* the key of every near-surface lane */
#include "knobfusion/backend/opencl/kernels/fusion_body.h"

#if KF_ENTRYID_LOOP == 0 && KF_XYZ_LOOP == 0
#define KF_COMBINED_ATTRS KF_ATTR_SINGLE_WI
#elif KF_ENTRYID_LOOP == 1
#define KF_COMBINED_ATTRS KF_ATTR_WG_SIZE(KF_ENTRYID_NUM_WI)
#elif KF_XYZ_LOOP == 1
#define KF_COMBINED_ATTRS KF_ATTR_WG_SIZE(KF_BLOCK_VOXELS)
#else
#define KF_COMBINED_ATTRS KF_ATTR_WG_SIZE(1)
#endif

/* Launch geometry: as Depth Fusion's (fusion.cl). `keys_global` must hold KF_COMBINED_NO_KEY
 * everywhere before the launch. */
__kernel KF_COMBINED_ATTRS void combined(__global const float* depth_global,
                                         __global const int* visible_slots, int num_visible,
                                         __global const kf_hash_entry* entries,
                                         __global kf_voxel* voxels, kf_intrinsics K, kf_pose T_C_W,
                                         kf_map_params params, __global const uchar* color,
                                         __global kf_voxel_rgb* colors,
                                         __global kf_ulong* keys_global) {
  KF_IMAGE_SIZE(K);
  KF_DECLARE_DEPTH(depth_global);
#if KF_SDF_LOCAL
  __local kf_ulong keys[KF_WIDTH * KF_HEIGHT];
  for (int i = (int)get_local_id(0); i < KF_WIDTH * KF_HEIGHT; i += (int)get_local_size(0))
    keys[i] = KF_COMBINED_NO_KEY;
  barrier(CLK_LOCAL_MEM_FENCE);
#else
  __global kf_ulong* keys = keys_global;
#endif
  KF_DECLARE_BLOCK_CACHES();
  fuse_visible_blocks(visible_slots, num_visible, entries, voxels, cache_in, cache_out, depth, K,
                      T_C_W, params, color, colors, keys);
#if KF_SDF_LOCAL
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int i = (int)get_local_id(0); i < KF_WIDTH * KF_HEIGHT; i += (int)get_local_size(0))
    keys_global[i] = keys[i];
#endif
}

/* Pixel keys to the (unfilled) point map. */
__kernel void combined_resolve(__global const kf_ulong* keys, __global const kf_hash_entry* entries,
                               __global const kf_voxel* voxels, kf_map_params params, kf_pose T_C_W,
                               kf_pose T_W_C, int width, int height, __global float4* points) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  kf_float3 p;
  float4 out = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
  if (kf_combined_resolve(keys[x + y * width], entries, voxels, params, T_C_W, T_W_C, &p))
    out = (float4)(p.x, p.y, p.z, 1.0f);
  points[x + y * width] = out;
}

/* One-pixel holes from their 3x3 neighbourhood (shared/combined.h kf_combined_fill_hole). */
__kernel void combined_fill(__global const float4* points, __global float4* filled, int width,
                            int height) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  kf_float3 f;
  filled[x + y * width] =
      kf_combined_fill_hole((__global const kf_float4*)points, width, height, x, y, &f)
          ? (float4)(f.x, f.y, f.z, 1.0f)
          : points[x + y * width];
}

/* Camera depth and splat radius of each selected point: the inputs of the footprint splat. */
__kernel void combined_depths(__global const float4* points, kf_pose T_C_W, int width, int height,
                              float fx, float voxel_m, int radius, __global float* z_map,
                              __global float* r_map) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  const float4 p = points[x + y * width];
  const float z = kf_combined_camera_depth(p.x, p.y, p.z, p.w, T_C_W);
  z_map[x + y * width] = z;
  r_map[x + y * width] = z > 0.0f ? kf_combined_splat_radius(z, fx, voxel_m, radius) : 0.0f;
}

/* Footprint splatting of the selected points (shared/combined.h kf_combined_splat_depth): the
 * point of every pixel on its own ray at the splatted depth. */
__kernel void combined_splat(__global const float* z_map, __global const float* r_map,
                             kf_intrinsics K, kf_map_params params, int radius, kf_pose T_W_C,
                             __global float4* points) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= K.width || y >= K.height) return;
  const float z =
      kf_combined_splat_depth(z_map, r_map, K.width, K.height, x, y, params.mu_m, radius);
  float4 out = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
  if (z > 0.0f) {
    const kf_float3 p = kf_pose_apply(T_W_C, kf_backproject(K, (float)x, (float)y, z));
    out = (float4)(p.x, p.y, p.z, 1.0f);
  }
  points[x + y * K.width] = out;
}

/* The same splat a row of pixels per work-item, for CPU devices (shared/combined.h
 * kf_combined_splat_row, whose loop over the row the compiler vectorises; the per-pixel
 * kernel's window loops are not, on PoCL): the same bits. `front`, `sum_wz`, `sum_w`: scratch,
 * one float per pixel. */
__kernel void combined_splat_rows(__global const float* z_map, __global const float* r_map,
                                  kf_intrinsics K, kf_map_params params, int radius, kf_pose T_W_C,
                                  __global float* front, __global float* sum_wz,
                                  __global float* sum_w, __global float4* points) {
  const int y = (int)get_global_id(0), width = K.width;
  if (y >= K.height) return;
  __global float* z_row = sum_wz + y * width;
  kf_combined_splat_row(z_map, r_map, width, K.height, y, params.mu_m, radius, front + y * width,
                        z_row, sum_w + y * width);
  for (int x = 0; x < width; ++x) {
    float4 out = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
    if (z_row[x] > 0.0f) {
      const kf_float3 p = kf_pose_apply(T_W_C, kf_backproject(K, (float)x, (float)y, z_row[x]));
      out = (float4)(p.x, p.y, p.z, 1.0f);
    }
    points[x + y * width] = out;
  }
}
