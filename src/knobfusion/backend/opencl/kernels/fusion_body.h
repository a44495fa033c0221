/* The block and voxel loops shared by Depth Fusion (fusion.cl) and Combined (combined.cl), in
 * every form their knobs select. The including file defines KF_AFTER_UPDATE(keys, pixel, eta,
 * sdf, slot, local) (what to do after a voxel was updated: nothing for fusion, the projection
 * map for combined) and KF_KEYS_SPACE (the address space of that map). */
#ifndef KF_FUSION_BODY_H
#define KF_FUSION_BODY_H

#include "knobfusion/backend/opencl/kernels/fusion_voxel.h"

#ifndef KF_VOXEL_VECTOR_EXTRAS
#define KF_VOXEL_VECTOR_EXTRAS KF_WITH_COLOR
#endif

/* The cache arrays live in local memory when the voxels are work-items of one group, else in
 * the work-item's private memory. */
#if KF_XYZ_LOOP == 1
#define KF_CACHE_SPACE __local
#else
#define KF_CACHE_SPACE
#endif

#if KF_CACHE_VOXELS == 0
#define KF_BLOCK_SPACE __global
#else
#define KF_BLOCK_SPACE KF_CACHE_SPACE
#endif

/* kf_color_update of voxel `index` of the colour array from pixel `pixel` of the frame. */
KF_FN void fuse_voxel_color(__global kf_voxel_rgb* colors, int index, __global const uchar* color,
                            int pixel, float eta, kf_map_params params) {
  colors[index] =
      kf_color_update(colors[index], eta, params.mu_m, (float)color[3 * pixel],
                      (float)color[3 * pixel + 1], (float)color[3 * pixel + 2], params.max_weight);
}

/* One voxel (local index i) of the block at voxel origin (vx0, vy0, vz0): reads from `in`,
 * writes the result to `out` (the same array unless CacheVoxels = 2). */
KF_FN void fuse_voxel(KF_BLOCK_SPACE kf_voxel* in, KF_BLOCK_SPACE kf_voxel* out, int i, int vx0,
                      int vy0, int vz0, KF_DEPTH_SPACE const float* depth, kf_intrinsics K,
                      kf_pose T_C_W, kf_map_params params, __global const uchar* color,
                      __global kf_voxel_rgb* colors, int color_base, int slot,
                      KF_KEYS_SPACE kf_ulong* keys) {
  const int x = i & 7, y = (i >> 3) & 7, z = i >> 6;
#if KF_BRANCH_POS == 0
  kf_voxel v = in[i];
#endif
  float eta, z_C;
  const int pixel =
      kf_observe_voxel(depth, K, T_C_W, params, vx0 + x, vy0 + y, vz0 + z, &eta, &z_C);
  if (pixel < 0) {
#if KF_CACHE_VOXELS == 2
    out[i] = in[i];
#endif
    return;
  }
#if KF_BRANCH_POS == 1
  kf_voxel v = in[i];
#endif
  out[i] = kf_tsdf_update(v, eta, params.mu_m, params.max_weight);
  KF_AFTER_UPDATE(keys, pixel, eta, out[i].sdf, slot, i);
#if KF_WITH_COLOR
  fuse_voxel_color(colors, color_base + i, color, pixel, eta, params);
#endif
}

#if KF_VOXEL_VECTOR > 1
#include "knobfusion/backend/opencl/kernels/fusion_vector.h"
#endif

/* All 512 voxels of one block by one work-item. */
KF_FN void fuse_block_loop(KF_BLOCK_SPACE kf_voxel* in, KF_BLOCK_SPACE kf_voxel* out, int vx0,
                           int vy0, int vz0, KF_DEPTH_SPACE const float* depth, kf_intrinsics K,
                           kf_pose T_C_W, kf_map_params params, __global const uchar* color,
                           __global kf_voxel_rgb* colors, int color_base, int slot,
                           KF_KEYS_SPACE kf_ulong* keys) {
#if KF_VOXEL_VECTOR > 1
  KF_UNROLL(KF_XYZ_UNROLL)
  for (int i0 = 0; i0 < KF_BLOCK_VOXELS; i0 += KF_VOXEL_VECTOR)
    fuse_voxels_vector(in, i0, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors, color_base,
                       slot, keys);
  (void)out;
#elif KF_XYZ_LOOP_FLAT
  KF_UNROLL(KF_XYZ_UNROLL)
  for (int i = 0; i < KF_BLOCK_VOXELS; ++i)
    fuse_voxel(in, out, i, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors, color_base, slot,
               keys);
#else
  for (int z = 0; z < KF_BLOCK_SIZE; ++z)
    for (int y = 0; y < KF_BLOCK_SIZE; ++y) {
      KF_UNROLL(KF_XYZ_UNROLL)
      for (int x = 0; x < KF_BLOCK_SIZE; ++x)
        fuse_voxel(in, out, kf_voxel_linear(x, y, z), vx0, vy0, vz0, depth, K, T_C_W, params, color,
                   colors, color_base, slot, keys);
    }
#endif
}

/* Fuses block `slot` of the hash table: the voxel loop or this work-item's voxel, with the
 * block cached as CacheVoxels says. `lid` is the voxel of this work-item when voxels are
 * work-items. Cache arrays are passed in (local arrays must be declared at kernel scope). */
KF_FN void fuse_block(int slot, int lid, __global const kf_hash_entry* entries,
                      __global kf_voxel* voxels, KF_CACHE_SPACE kf_voxel* cache_in,
                      KF_CACHE_SPACE kf_voxel* cache_out, KF_DEPTH_SPACE const float* depth,
                      kf_intrinsics K, kf_pose T_C_W, kf_map_params params,
                      __global const uchar* color, __global kf_voxel_rgb* colors,
                      KF_KEYS_SPACE kf_ulong* keys) {
  const kf_hash_entry e = entries[slot];
  __global kf_voxel* block = voxels + e.ptr * KF_BLOCK_VOXELS;
  const int vx0 = e.x * KF_BLOCK_SIZE, vy0 = e.y * KF_BLOCK_SIZE, vz0 = e.z * KF_BLOCK_SIZE;
  const int color_base = e.ptr * KF_BLOCK_VOXELS;
#if KF_CACHE_VOXELS == 0
  (void)cache_in;
  (void)cache_out;
#if KF_XYZ_LOOP == 1
  fuse_voxel(block, block, lid, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors, color_base,
             slot, keys);
#else
  fuse_block_loop(block, block, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors, color_base,
                  slot, keys);
#endif
#else /* cached */
#if KF_CACHE_VOXELS == 1
  KF_CACHE_SPACE kf_voxel* out_cache = cache_in;
#else
  KF_CACHE_SPACE kf_voxel* out_cache = cache_out;
#endif
#if KF_XYZ_LOOP == 1
  cache_in[lid] = block[lid];
  barrier(CLK_LOCAL_MEM_FENCE);
  fuse_voxel(cache_in, out_cache, lid, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors,
             color_base, slot, keys);
  barrier(CLK_LOCAL_MEM_FENCE);
  block[lid] = out_cache[lid];
  barrier(CLK_LOCAL_MEM_FENCE); /* the next block may reuse the cache */
#else
  KF_UNROLL(KF_VOXEL_UNROLL)
  for (int i = 0; i < KF_BLOCK_VOXELS; ++i) cache_in[i] = block[i];
  fuse_block_loop(cache_in, out_cache, vx0, vy0, vz0, depth, K, T_C_W, params, color, colors,
                  color_base, slot, keys);
  KF_UNROLL(KF_VOXEL_OUT_UNROLL)
  for (int i = 0; i < KF_BLOCK_VOXELS; ++i) block[i] = out_cache[i];
#endif
#endif
}

/* Kernel-scope declarations every block-loop kernel needs (OpenCL 1.2 allows __local arrays only
 * at kernel scope): `depth` (local copy with DepthLocal, else the global image) and the block
 * caches of CacheVoxels. */
#if KF_DEPTH_LOCAL
#define KF_DECLARE_DEPTH(depth_global)       \
  __local float depth[KF_WIDTH * KF_HEIGHT]; \
  kf_load_depth_local((depth_global), depth, KF_WIDTH* KF_HEIGHT)
#else
#define KF_DECLARE_DEPTH(depth_global) __global const float* depth = (depth_global)
#endif

#if KF_CACHE_VOXELS != 0 && KF_XYZ_LOOP == 1
#define KF_DECLARE_BLOCK_CACHES()                                                 \
  __local kf_voxel cache_in[KF_BLOCK_VOXELS];                                     \
  __local kf_voxel cache_out_storage[KF_CACHE_VOXELS == 2 ? KF_BLOCK_VOXELS : 1]; \
  __local kf_voxel* cache_out = cache_out_storage
#elif KF_CACHE_VOXELS != 0
#define KF_DECLARE_BLOCK_CACHES()                                         \
  kf_voxel cache_in[KF_BLOCK_VOXELS];                                     \
  kf_voxel cache_out_storage[KF_CACHE_VOXELS == 2 ? KF_BLOCK_VOXELS : 1]; \
  kf_voxel* cache_out = cache_out_storage
#else
#define KF_DECLARE_BLOCK_CACHES()        \
  KF_CACHE_SPACE kf_voxel* cache_in = 0; \
  KF_CACHE_SPACE kf_voxel* cache_out = 0
#endif

/* The visible blocks in the loop form EntryIdLoop selects (launch geometry: fusion.cl). */
KF_FN void fuse_visible_blocks(__global const int* visible_slots, int num_visible,
                               __global const kf_hash_entry* entries, __global kf_voxel* voxels,
                               KF_CACHE_SPACE kf_voxel* cache_in,
                               KF_CACHE_SPACE kf_voxel* cache_out,
                               KF_DEPTH_SPACE const float* depth, kf_intrinsics K, kf_pose T_C_W,
                               kf_map_params params, __global const uchar* color,
                               __global kf_voxel_rgb* colors, KF_KEYS_SPACE kf_ulong* keys) {
#if KF_ENTRYID_LOOP == 0
  const int lid = KF_XYZ_LOOP == 1 ? (int)get_local_id(0) : 0;
  KF_UNROLL(KF_ENTRYID_UNROLL)
  for (int b = 0; b < num_visible; ++b)
    fuse_block(visible_slots[b], lid, entries, voxels, cache_in, cache_out, depth, K, T_C_W, params,
               color, colors, keys);
#elif KF_ENTRYID_LOOP == 1
  const int b = (int)get_global_id(0);
  if (b < num_visible)
    fuse_block(visible_slots[b], 0, entries, voxels, cache_in, cache_out, depth, K, T_C_W, params,
               color, colors, keys);
#else
  const int b = (int)get_group_id(0);
  const int lid = KF_XYZ_LOOP == 1 ? (int)get_local_id(0) : 0;
  fuse_block(visible_slots[b], lid, entries, voxels, cache_in, cache_out, depth, K, T_C_W, params,
             color, colors, keys);
#endif
}

#endif /* KF_FUSION_BODY_H */
