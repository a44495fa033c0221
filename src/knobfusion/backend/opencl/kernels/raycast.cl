/* Ray Casting (the paper's Section IV-B) with its knobs:
 *   KF_INTERPOLATE, KF_REFINE   trilinear reads near the surface; the re-read correction
 *   KF_INDEX_CACHE              remember the last block looked up (initialised: the paper's
 *                               release left it uninitialised)
 *   KF_HASH_CLCACHE, KF_VOXEL_CLCACHE  the FPGA compiler's load caches (off = volatile loads;
 *                               no effect on CPUs and GPUs)
 *   KF_USE_WI                   0 one work-item loops over all pixels, 1 a work-item per pixel
 *   KF_MINMAX                   0 march from the camera to max depth, 1 end from the range
 *                               image, 2 start and end from it
 *   KF_HARDCODE_SIZE            the image size as a compile-time constant
 *   KF_RAY_VECTOR               (ours) 8 or 16 rays of a row per work-item, marched in lock
 *                               step as OpenCL vectors (raycast_vector.h); 1 a ray each
 * The march itself is shared/raycast.h's kf_cast_ray, the CPU backend's. */
#include "knobfusion/backend/opencl/kernels/image_size.h"
#include "knobfusion/backend/opencl/kernels/kernel_common.h"

/* HashClcache / VoxelClcache = 0 on the FPGA: volatile loads get no compiler cache. */
#if KF_FPGA && !KF_HASH_CLCACHE
#define KF_HASH_SPACE volatile __global
#endif
#if KF_FPGA && !KF_VOXEL_CLCACHE
#define KF_VOXEL_SPACE volatile __global
#endif
#include "knobfusion/shared/raycast.h"

/* The near plane of a ray that does not start from the range image (CPU backend: the same). */
#define KF_RAY_NEAR_M 0.05f

#if KF_RAY_VECTOR > 1
#include "knobfusion/backend/opencl/kernels/raycast_vector.h"
#endif

KF_FN void cast_pixel(int x, int y, KF_HASH_SPACE const kf_hash_entry* entries,
                      KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params, kf_pose T_W_C,
                      kf_intrinsics K, __global const float* range_min,
                      __global const float* range_max, int tiles_x, float max_depth_m,
                      __global float4* points) {
  const int tile = (y / 8) * tiles_x + x / 8; /* kRangeTile = 8 */
  const float lo = range_min[tile], hi = range_max[tile];
  float4 out = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
  if (lo <= hi) {
    const float z_start = KF_MINMAX == 2 ? lo : KF_RAY_NEAR_M;
    const float z_end = KF_MINMAX >= 1 ? hi : max_depth_m;
    kf_ray_knobs knobs;
    knobs.interpolate = KF_INTERPOLATE;
    knobs.refine = KF_REFINE;
    knobs.index_cache = KF_INDEX_CACHE;
    kf_float3 p_W;
    if (kf_cast_ray(entries, voxels, params, T_W_C, K, (float)x, (float)y, z_start, z_end, knobs,
                    &p_W))
      out = (float4)(p_W.x, p_W.y, p_W.z, 1.0f);
  }
  points[x + y * K.width] = out;
}

#if KF_USE_WI
#define KF_RAYCAST_ATTRS
#else
#define KF_RAYCAST_ATTRS KF_ATTR_SINGLE_WI
#endif

__kernel KF_RAYCAST_ATTRS void raycast(KF_HASH_SPACE const kf_hash_entry* entries,
                                       KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                       kf_pose T_W_C, kf_intrinsics K,
                                       __global const float* range_min,
                                       __global const float* range_max, int tiles_x,
                                       float max_depth_m, __global float4* points) {
  KF_IMAGE_SIZE(K);
#if KF_USE_WI && KF_RAY_VECTOR > 1
  const int x0 = (int)get_global_id(0) * KF_RAY_VECTOR, y = (int)get_global_id(1);
  if (x0 < K.width && y < K.height)
    cast_pixels_vector(x0, y, entries, voxels, params, T_W_C, K, range_min, range_max, tiles_x,
                       max_depth_m, points);
#elif KF_USE_WI
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x < K.width && y < K.height)
    cast_pixel(x, y, entries, voxels, params, T_W_C, K, range_min, range_max, tiles_x, max_depth_m,
               points);
#else
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x)
      cast_pixel(x, y, entries, voxels, params, T_W_C, K, range_min, range_max, tiles_x,
                 max_depth_m, points);
#endif
}
