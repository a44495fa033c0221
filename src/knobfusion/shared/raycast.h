/* Ray casting of the TSDF (InfiniTAM v2's castRay with the paper's knobs as parameters):
 * march from z_start to z_end along a pixel's ray, a whole block where the hash has none, else
 * max(sdf * mu / voxel, 1) voxels; stop at the first sdf <= 0 that follows free space (a positive
 * or unallocated sample), so that a ray starting behind a surface does not report its back. */
#ifndef KF_SHARED_RAYCAST_H
#define KF_SHARED_RAYCAST_H

#include "knobfusion/shared/voxel_access.h"

/* Distance along dir (voxel units) from p to just past the face where the ray leaves p's block.
 * Stepping a fixed 8 voxels through unallocated space, as InfiniTAM and the paper's release
 * do, can land behind the thin band of observed voxels of the next block and miss the
 * surface; stepping to the next block's face enters every allocated block at its boundary. */
KF_FN float kf_block_exit_distance(kf_float3 p, kf_float3 dir) {
  const float bs = (float)KF_BLOCK_SIZE;
  float t = 1e30f;
  const float px = p.x, py = p.y, pz = p.z;
  if (dir.x != 0.0f)
    t = KF_FMIN(t, ((KF_FLOOR(px / bs) + (dir.x > 0.0f ? 1.0f : 0.0f)) * bs - px) / dir.x);
  if (dir.y != 0.0f)
    t = KF_FMIN(t, ((KF_FLOOR(py / bs) + (dir.y > 0.0f ? 1.0f : 0.0f)) * bs - py) / dir.y);
  if (dir.z != 0.0f)
    t = KF_FMIN(t, ((KF_FLOOR(pz / bs) + (dir.z > 0.0f ? 1.0f : 0.0f)) * bs - pz) / dir.z);
  /* Just past the face (and never a zero step when p sits on it). */
  return KF_FMAX(t, 0.0f) + 0.01f;
}

/* Knobs of one ray (compile-time constants in the OpenCL kernels). */
typedef struct {
  int interpolate; /* trilinear reads near the surface (paper: Interpolate) */
  int refine;      /* a second, re-read correction step after the crossing (paper: Refine) */
  int index_cache; /* remember the last block looked up (paper: IndexCache) */
} kf_ray_knobs;

KF_FN float kf_read_sdf(KF_HASH_SPACE const kf_hash_entry* entries,
                        KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params, kf_float3 p,
                        int interpolated, kf_block_cache* cache, int* found) {
  return interpolated ? kf_read_sdf_interpolated(entries, voxels, params, p, cache, found)
                      : kf_read_sdf_nearest(entries, voxels, params, p, cache, found);
}

/* Casts the ray of pixel (u, v) between camera depths z_start and z_end (metres). On a hit
 * returns 1 and the surface point in the world frame (metres). */
KF_FN int kf_cast_ray(KF_HASH_SPACE const kf_hash_entry* entries,
                      KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params, kf_pose T_W_C,
                      kf_intrinsics K, float u, float v, float z_start, float z_end,
                      kf_ray_knobs knobs, kf_float3* p_W) {
  const float inv_voxel = 1.0f / params.voxel_size_m;
  const kf_float3 s_W = kf_pose_apply(T_W_C, kf_backproject(K, u, v, z_start));
  const kf_float3 e_W = kf_pose_apply(T_W_C, kf_backproject(K, u, v, z_end));
  const kf_float3 start = kf_scale3(s_W, inv_voxel);
  const kf_float3 diff = kf_sub3(kf_scale3(e_W, inv_voxel), start);
  const float length = kf_length3(diff);
  if (!(length > 0.0f)) return 0;
  const kf_float3 dir = kf_scale3(diff, 1.0f / length);
  const float mu_voxels = params.mu_m * inv_voxel; /* InfiniTAM's stepScale */

  kf_block_cache cache_storage = kf_block_cache_init();
  kf_block_cache* cache = knobs.index_cache ? &cache_storage : 0;
  kf_float3 p = start;
  float t = 0.0f;
  float sdf = 1.0f;
  int seen_positive = 0;
  int hit = 0;
  while (t < length) {
    int found;
    sdf = kf_read_sdf_nearest(entries, voxels, params, p, cache, &found);
    float step;
    if (!found) {
      seen_positive = 1; /* unallocated space is free space */
      /* Nearest reads see the block of voxel floor(p + 0.5): its faces are where p + 0.5
       * crosses a multiple of 8. */
      step = kf_block_exit_distance(kf_add3(p, kf_f3(0.5f, 0.5f, 0.5f)), dir);
    } else {
      if (knobs.interpolate && sdf <= 0.1f && sdf >= -0.5f)
        sdf = kf_read_sdf_interpolated(entries, voxels, params, p, cache, &found);
      if (sdf <= 0.0f) {
        /* Entering solid without having seen free space means the ray began behind a
         * surface (a back face): keep marching until it leaves it. */
        if (seen_positive) {
          hit = 1;
          break;
        }
      } else {
        seen_positive = 1;
      }
      step = KF_FMAX(sdf * mu_voxels, 1.0f);
    }
    p = kf_add3(p, kf_scale3(dir, step));
    t += step;
  }
  if (!hit) return 0;
  /* The crossing lies sdf * mu behind the last sample: one step back for free (no read)... */
  p = kf_add3(p, kf_scale3(dir, sdf * mu_voxels));
  if (knobs.refine) {
    /* ...and one more after re-reading the TSDF there (InfiniTAM's second correction). */
    int found;
    sdf = kf_read_sdf(entries, voxels, params, p, knobs.interpolate, cache, &found);
    p = kf_add3(p, kf_scale3(dir, sdf * mu_voxels));
  }
  *p_W = kf_scale3(p, params.voxel_size_m);
  return 1;
}

/* Normal at a pixel of a point map from its 4-neighbours (the caller checks they exist),
 * pointing towards the camera that produced the map: camera x right, y down, so
 * cross(d/dy, d/dx) faces -z. Returns 0 for a degenerate neighbourhood. */
KF_FN int kf_point_map_normal(kf_float3 left, kf_float3 right, kf_float3 up, kf_float3 down,
                              kf_float3* normal) {
  const kf_float3 dx = kf_sub3(right, left);
  const kf_float3 dy = kf_sub3(down, up);
  const kf_float3 n = kf_cross3(dy, dx);
  const float len = kf_length3(n);
  if (!(len > 0.0f)) return 0;
  *normal = kf_scale3(n, 1.0f / len);
  return 1;
}

#endif /* KF_SHARED_RAYCAST_H */
