/* Small kernels that keep the device map in step with the host's allocation, turn point maps
 * into normal maps and read the model's colour at them. No knobs. */
#include "knobfusion/backend/opencl/kernels/kernel_common.h"
#include "knobfusion/shared/raycast.h"
#include "knobfusion/shared/tsdf_update.h"

/* entries[slots[i]] = values[i]: the hash slots the host changed this frame. */
__kernel void scatter_entries(__global kf_hash_entry* entries, __global const int* slots,
                              __global const kf_hash_entry* values, int n) {
  const int i = (int)get_global_id(0);
  if (i < n) entries[slots[i]] = values[i];
}

/* Empties the voxels (and colours) of newly allocated pool blocks. */
__kernel void init_blocks(__global kf_voxel* voxels, __global kf_voxel_rgb* colors,
                          __global const int* blocks, int n, int with_color) {
  const int i = (int)get_global_id(0);
  if (i >= n * KF_BLOCK_VOXELS) return;
  const int index = blocks[i / KF_BLOCK_VOXELS] * KF_BLOCK_VOXELS + i % KF_BLOCK_VOXELS;
  voxels[index] = kf_voxel_empty();
  if (with_color) {
    kf_voxel_rgb c;
    c.r = 0;
    c.g = 0;
    c.b = 0;
    c.w = 0;
    colors[index] = c;
  }
}

KF_FN kf_float3 xyz4(float4 v) {
  return kf_f3(v.x, v.y, v.z);
}

/* The CPU backend's compute_point_map_normals: 4-neighbour cross product, border = invalid. */
__kernel void point_normals(__global const float4* points, __global float4* normals, int width,
                            int height) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  float4 out = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
  if (x > 0 && y > 0 && x < width - 1 && y < height - 1) {
    const int i = x + y * width;
    const float4 c = points[i], l = points[i - 1], r = points[i + 1], u = points[i - width],
                 d = points[i + width];
    kf_float3 n;
    if (c.w > 0.0f && l.w > 0.0f && r.w > 0.0f && u.w > 0.0f && d.w > 0.0f &&
        kf_point_map_normal(xyz4(l), xyz4(r), xyz4(u), xyz4(d), &n))
      out = (float4)(n.x, n.y, n.z, 1.0f);
  }
  normals[x + y * width] = out;
}

/* The CPU backend's cpu_sample_model_colors: kf_read_color_interpolated at each surface point
 * (r, g, b in 0-255, w = 1), 0 where there is no point or no colour. */
__kernel void model_colors(__global const kf_hash_entry* entries,
                           __global const kf_voxel_rgb* colors, kf_map_params params,
                           __global const float4* points, __global float4* out, int width,
                           int height) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = x + y * width;
  const float4 p = points[i];
  const float inv_voxel = 1.0f / params.voxel_size_m;
  kf_block_cache cache = kf_block_cache_init();
  kf_float3 rgb;
  out[i] = p.w > 0.0f && kf_read_color_interpolated(
                             entries, colors, params,
                             kf_f3(p.x * inv_voxel, p.y * inv_voxel, p.z * inv_voxel), &cache, &rgb)
               ? (float4)(rgb.x, rgb.y, rgb.z, 1.0f)
               : (float4)(0.0f, 0.0f, 0.0f, 0.0f);
}
