/* Reading the TSDF at a point given in voxel units (world metres / voxel size): nearest voxel
 * or trilinear interpolation of the 8 around it. Missing blocks read as "free space" (sdf 1,
 * found = 0), as in InfiniTAM's readVoxel. */
#ifndef KF_SHARED_VOXEL_ACCESS_H
#define KF_SHARED_VOXEL_ACCESS_H

#include "knobfusion/shared/hashing.h"
#include "knobfusion/shared/tsdf_update.h"

/* The voxel at integer voxel coordinates. `cache` may be 0 (no index cache). */
KF_FN kf_voxel kf_read_voxel(KF_HASH_SPACE const kf_hash_entry* entries,
                             KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params, int vx,
                             int vy, int vz, kf_block_cache* cache, int* found) {
  const int bx = kf_block_of(vx), by = kf_block_of(vy), bz = kf_block_of(vz);
  int ptr;
  if (cache != 0 && cache->bx == bx && cache->by == by && cache->bz == bz) {
    ptr = cache->ptr;
  } else {
    ptr = kf_find_block(entries, params, bx, by, bz);
    if (cache != 0) {
      cache->bx = bx;
      cache->by = by;
      cache->bz = bz;
      cache->ptr = ptr;
    }
  }
  if (ptr < 0) {
    *found = 0;
    return kf_voxel_empty();
  }
  *found = 1;
  /* (not named `local`: a keyword of OpenCL C) */
  const int index =
      kf_voxel_linear(vx - bx * KF_BLOCK_SIZE, vy - by * KF_BLOCK_SIZE, vz - bz * KF_BLOCK_SIZE);
  return voxels[ptr * KF_BLOCK_VOXELS + index];
}

/* sdf (fraction of mu) of the voxel nearest to p (voxel units). */
KF_FN float kf_read_sdf_nearest(KF_HASH_SPACE const kf_hash_entry* entries,
                                KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                kf_float3 p, kf_block_cache* cache, int* found) {
  const kf_voxel v =
      kf_read_voxel(entries, voxels, params, (int)KF_FLOOR(p.x + 0.5f), (int)KF_FLOOR(p.y + 0.5f),
                    (int)KF_FLOOR(p.z + 0.5f), cache, found);
  return kf_sdf_to_float(v.sdf);
}

/* Trilinear sdf at p (voxel units); found when any of the 8 voxels was in an allocated block. */
KF_FN float kf_read_sdf_interpolated(KF_HASH_SPACE const kf_hash_entry* entries,
                                     KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                     kf_float3 p, kf_block_cache* cache, int* found) {
  const float fx = KF_FLOOR(p.x), fy = KF_FLOOR(p.y), fz = KF_FLOOR(p.z);
  const int x0 = (int)fx, y0 = (int)fy, z0 = (int)fz;
  const float ax = p.x - fx, ay = p.y - fy, az = p.z - fz;
  float s[8];
  int any = 0;
  for (int i = 0; i < 8; ++i) {
    int f;
    const kf_voxel v = kf_read_voxel(entries, voxels, params, x0 + (i & 1), y0 + ((i >> 1) & 1),
                                     z0 + ((i >> 2) & 1), cache, &f);
    s[i] = kf_sdf_to_float(v.sdf);
    any |= f;
  }
  *found = any;
  const float x00 = s[0] + ax * (s[1] - s[0]), x10 = s[2] + ax * (s[3] - s[2]);
  const float x01 = s[4] + ax * (s[5] - s[4]), x11 = s[6] + ax * (s[7] - s[6]);
  const float y0v = x00 + ay * (x10 - x00), y1v = x01 + ay * (x11 - x01);
  return y0v + az * (y1v - y0v);
}

#endif /* KF_SHARED_VOXEL_ACCESS_H */
