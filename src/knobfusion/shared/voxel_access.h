/* Reading the TSDF at a point given in voxel units (world metres / voxel size): nearest voxel
 * or trilinear interpolation of the 8 around it. Missing blocks read as "free space" (sdf 1,
 * found = 0), as in InfiniTAM's readVoxel. */
#ifndef KF_SHARED_VOXEL_ACCESS_H
#define KF_SHARED_VOXEL_ACCESS_H

#include "knobfusion/shared/hashing.h"
#include "knobfusion/shared/tsdf_update.h"

/* The voxel-pool index of the voxel at integer voxel coordinates (into the voxels and the
 * colours alike), or -1 when its block is not allocated. `cache` may be 0 (no index cache). */
KF_FN int kf_voxel_index(KF_HASH_SPACE const kf_hash_entry* entries, kf_map_params params, int vx,
                         int vy, int vz, kf_block_cache* cache) {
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
  if (ptr < 0) return -1;
  /* (not named `local`: a keyword of OpenCL C) */
  return ptr * KF_BLOCK_VOXELS +
         kf_voxel_linear(vx - bx * KF_BLOCK_SIZE, vy - by * KF_BLOCK_SIZE, vz - bz * KF_BLOCK_SIZE);
}

/* The voxel at integer voxel coordinates. `cache` may be 0 (no index cache). */
KF_FN kf_voxel kf_read_voxel(KF_HASH_SPACE const kf_hash_entry* entries,
                             KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params, int vx,
                             int vy, int vz, kf_block_cache* cache, int* found) {
  const int index = kf_voxel_index(entries, params, vx, vy, vz, cache);
  *found = index >= 0;
  return index >= 0 ? voxels[index] : kf_voxel_empty();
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

/* Colour at p (voxel units; the model's colour where the ray cast found its surface): the
 * trilinear weights of the 8 voxels around p, over those that hold a colour (colour weight > 0),
 * renormalised. Returns 1 and writes rgb (0-255) when those voxels carry at least half of the
 * trilinear weight: a surface point at the edge of what was seen in colour has none. Each
 * distinct block of the 8 is looked up once (usually all 8 share one): alternating between two
 * blocks would defeat a one-block cache. */
KF_FN int kf_read_color_interpolated(KF_HASH_SPACE const kf_hash_entry* entries,
                                     KF_VOXEL_SPACE const kf_voxel_rgb* colors,
                                     kf_map_params params, kf_float3 p, kf_block_cache* cache,
                                     kf_float3* rgb) {
  const float fx = KF_FLOOR(p.x), fy = KF_FLOOR(p.y), fz = KF_FLOOR(p.z);
  const int x0 = (int)fx, y0 = (int)fy, z0 = (int)fz;
  const float ax = p.x - fx, ay = p.y - fy, az = p.z - fz;
  /* The blocks of the lower and upper corners per axis (equal unless p straddles a border). */
  const int bx[2] = {kf_block_of(x0), kf_block_of(x0 + 1)};
  const int by[2] = {kf_block_of(y0), kf_block_of(y0 + 1)};
  const int bz[2] = {kf_block_of(z0), kf_block_of(z0 + 1)};
  int ptr[8];
  float r = 0.0f, g = 0.0f, b = 0.0f, weight = 0.0f;
  for (int i = 0; i < 8; ++i) {
    const int ix = i & 1, iy = (i >> 1) & 1, iz = (i >> 2) & 1;
    /* The corner without its highest set bit whose block is this one's, if any. */
    int same = -1;
    if (iz && bz[1] == bz[0])
      same = i & 3;
    else if (!iz && iy && by[1] == by[0])
      same = i & 1;
    else if (!iz && !iy && ix && bx[1] == bx[0])
      same = 0;
    if (same >= 0) {
      ptr[i] = ptr[same];
    } else if (cache != 0 && cache->bx == bx[ix] && cache->by == by[iy] && cache->bz == bz[iz]) {
      ptr[i] = cache->ptr;
    } else {
      ptr[i] = kf_find_block(entries, params, bx[ix], by[iy], bz[iz]);
      if (cache != 0) {
        cache->bx = bx[ix];
        cache->by = by[iy];
        cache->bz = bz[iz];
        cache->ptr = ptr[i];
      }
    }
    if (ptr[i] < 0) continue;
    const int vx = x0 + ix, vy = y0 + iy, vz = z0 + iz;
    const kf_voxel_rgb c =
        colors[ptr[i] * KF_BLOCK_VOXELS + kf_voxel_linear(vx - bx[ix] * KF_BLOCK_SIZE,
                                                          vy - by[iy] * KF_BLOCK_SIZE,
                                                          vz - bz[iz] * KF_BLOCK_SIZE)];
    if (c.w == 0) continue;
    const float w = (ix ? ax : 1.0f - ax) * (iy ? ay : 1.0f - ay) * (iz ? az : 1.0f - az);
    r += w * (float)c.r;
    g += w * (float)c.g;
    b += w * (float)c.b;
    weight += w;
  }
  if (!(weight >= 0.5f)) return 0;
  *rgb = kf_f3(r / weight, g / weight, b / weight);
  return 1;
}

#endif /* KF_SHARED_VOXEL_ACCESS_H */
