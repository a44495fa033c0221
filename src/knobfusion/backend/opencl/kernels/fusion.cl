/* Depth Fusion (the paper's Section IV-A) with its knobs:
 *   KF_ENTRYID_LOOP  0 one work-item loops over the visible blocks, 1 a work-item per block,
 *                    2 a work-group per block;            KF_ENTRYID_NUM_WI: work-group size of 1
 *   KF_XYZ_LOOP      0 a loop over the 512 voxels, 1 a work-item per voxel (512 per group)
 *   KF_CACHE_VOXELS  0 update in global memory, 1 copy the block in and back, 2 in/out arrays
 *   KF_XYZ_LOOP_FLAT, KF_XYZ_UNROLL, KF_ENTRYID_UNROLL, KF_VOXEL_UNROLL, KF_VOXEL_OUT_UNROLL
 *   KF_DEPTH_LOCAL   the depth image in local memory (needs KF_HARDCODE_SIZE)
 *   KF_BRANCH_POS    read the voxel before (0) or after (1) the projection and depth tests
 *   KF_VOXEL_VECTOR  (ours) 8 or 16 voxels per step of the voxel loop as OpenCL vectors
 *                    (fusion_vector.h); 1 the scalar forms
 *   KF_COMPUTE_UNITS, KF_SIMD: FPGA attributes only.
 * Every form computes the same update (shared/tsdf_update.h); the knobs change only the
 * loop structure and memory traffic. */
#define KF_KEYS_SPACE __global
#define KF_AFTER_UPDATE(keys, pixel, eta, sdf, slot, index) \
  do {                                                      \
  } while (0)
#include "knobfusion/backend/opencl/kernels/fusion_body.h"

#if KF_ENTRYID_LOOP == 0 && KF_XYZ_LOOP == 0
#define KF_FUSE_ATTRS KF_ATTR_SINGLE_WI
#elif KF_ENTRYID_LOOP == 1
#define KF_FUSE_ATTRS KF_ATTR_WG_SIZE(KF_ENTRYID_NUM_WI)
#elif KF_XYZ_LOOP == 1
#define KF_FUSE_ATTRS \
  KF_ATTR_WG_SIZE(KF_BLOCK_VOXELS) KF_ATTR_COMPUTE_UNITS(KF_COMPUTE_UNITS) KF_ATTR_SIMD(KF_SIMD)
#else
#define KF_FUSE_ATTRS KF_ATTR_WG_SIZE(1) KF_ATTR_COMPUTE_UNITS(KF_COMPUTE_UNITS)
#endif

/* Launch geometry (block_loop_geometry in opencl_map_backend.cpp follows the same table):
 *   entryid 0, xyz 0: global 1, local 1        entryid 0, xyz 1: global 512, local 512
 *   entryid 1:        global roundup(n, NUM_WI), local NUM_WI
 *   entryid 2, xyz 0: global n, local 1         entryid 2, xyz 1: global n * 512, local 512 */
__kernel KF_FUSE_ATTRS void fuse(__global const float* depth_global,
                                 __global const int* visible_slots, int num_visible,
                                 __global const kf_hash_entry* entries, __global kf_voxel* voxels,
                                 kf_intrinsics K, kf_pose T_C_W, kf_map_params params,
                                 __global const uchar* color, __global kf_voxel_rgb* colors) {
  KF_IMAGE_SIZE(K);
  KF_DECLARE_DEPTH(depth_global);
  KF_DECLARE_BLOCK_CACHES();
  fuse_visible_blocks(visible_slots, num_visible, entries, voxels, cache_in, cache_out, depth, K,
                      T_C_W, params, color, colors, 0);
}
