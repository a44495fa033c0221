/* RayVector (ours): a work-item marches the rays of KF_RAY_VECTOR consecutive pixels of a row in
 * lock step with OpenCL vector types: block look-ups (index cache, hash chain), voxel reads,
 * trilinear reads and steps for every lane at once, a lane leaving the loop when it hits or
 * reaches its end. PoCL's LLVM does not vectorise the scalar march (a data-dependent loop per
 * work-item); this form is AVX-512 code on a CPU device. Each lane does shared/raycast.h's
 * kf_cast_ray (and voxel_access.h's reads, hashing.h's look-up) operation for operation, so the
 * points are the scalar kernel's. */
#ifndef KF_RAYCAST_VECTOR_H
#define KF_RAYCAST_VECTOR_H

#ifndef __ENDIAN_LITTLE__
#error "RayVector reads hash entries and voxels as little-endian words; this device is big-endian"
#endif

#define KF_VW KF_RAY_VECTOR
#include "knobfusion/backend/opencl/kernels/vector_lanes.h"

typedef struct {
  kf_vint bx, by, bz, ptr;
} kf_vblock_cache;

/* kf_find_block for the lanes in `need` (others return -1), through the index cache when the
 * knob is on (kf_read_voxel's use of it). */
KF_FN kf_vint kf_vfind_block(KF_HASH_SPACE const kf_hash_entry* entries, kf_map_params params,
                             kf_vint bx, kf_vint by, kf_vint bz, kf_vint need,
                             kf_vblock_cache* cache) {
  kf_vint ptr = (kf_vint)(-1);
#if KF_INDEX_CACHE
  const kf_vint cached = need & (bx == cache->bx) & (by == cache->by) & (bz == cache->bz);
  ptr = select(ptr, cache->ptr, cached);
  need &= ~cached;
  const kf_vint looked_up = need;
#else
  (void)cache;
#endif
  if (any(need)) {
    /* kf_hash_block, then the bucket's chain into the excess list */
    const kf_vuint h = ((KF_VAS_UINT(bx) * 73856093u) ^ (KF_VAS_UINT(by) * 19349669u) ^
                        (KF_VAS_UINT(bz) * 83492791u)) &
                       params.bucket_mask;
    kf_vint slot = KF_VAS_INT(h);
    /* An entry as 4 words {x | y << 16, z | pad << 16, offset, ptr}: 32-bit gathers (a CPU has
     * no 16-bit gather; per-lane 16-bit loads cost twice as much). */
    KF_HASH_SPACE const int* words = (KF_HASH_SPACE const int*)entries;
    for (int hops = 0; hops <= params.excess_size && any(need); ++hops) {
      const kf_vint s = select((kf_vint)0, slot, need) * 4;
      kf_vint xy, zp, eptr, eoff;
      KF_VGATHER_INT(xy, words, s, );
      KF_VGATHER_INT(zp, words, s + 1, );
      KF_VGATHER_INT(eoff, words, s + 2, );
      KF_VGATHER_INT(eptr, words, s + 3, );
      const kf_vint ex = (xy << 16) >> 16, ey = xy >> 16, ez = (zp << 16) >> 16;
      const kf_vint match = need & (ex == bx) & (ey == by) & (ez == bz) & (eptr >= 0);
      ptr = select(ptr, eptr, match);
      need &= ~match & (eoff >= 1);
      slot = select(slot, params.num_buckets + eoff - 1, need);
    }
  }
#if KF_INDEX_CACHE
  cache->bx = select(cache->bx, bx, looked_up);
  cache->by = select(cache->by, by, looked_up);
  cache->bz = select(cache->bz, bz, looked_up);
  cache->ptr = select(cache->ptr, ptr, looked_up);
#endif
  return ptr;
}

/* kf_block_of: floor(v / 8) for negative v too. */
KF_FN kf_vint kf_vblock_of(kf_vint v) {
  return select(v / KF_BLOCK_SIZE, (v - (KF_BLOCK_SIZE - 1)) / KF_BLOCK_SIZE, v < 0);
}

/* kf_read_voxel's sdf (as a float, kf_sdf_to_float) at integer voxel coordinates for the lanes
 * in `need`; *found: the lanes whose block is allocated. Other lanes read the empty voxel. */
KF_FN kf_vfloat kf_vread_sdf_at(KF_HASH_SPACE const kf_hash_entry* entries,
                                KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                kf_vint vx, kf_vint vy, kf_vint vz, kf_vint need,
                                kf_vblock_cache* cache, kf_vint* found) {
  const kf_vint bx = kf_vblock_of(vx), by = kf_vblock_of(vy), bz = kf_vblock_of(vz);
  const kf_vint ptr = kf_vfind_block(entries, params, bx, by, bz, need, cache);
  *found = need & (ptr >= 0);
  const kf_vint index = (vx - bx * KF_BLOCK_SIZE) + (vy - by * KF_BLOCK_SIZE) * KF_BLOCK_SIZE +
                        (vz - bz * KF_BLOCK_SIZE) * KF_BLOCK_SIZE * KF_BLOCK_SIZE;
  const kf_vint at = select((kf_vint)0, ptr * KF_BLOCK_VOXELS + index, *found);
  /* The voxel as one word, sdf in its low 16 bits. */
  kf_vint raw;
  KF_VGATHER_INT(raw, (KF_VOXEL_SPACE const int*)voxels, at, );
  raw = select((kf_vint)KF_SDF_EMPTY, (raw << 16) >> 16, *found);
  return KF_VCONVERT_FLOAT(raw) * (1.0f / KF_SDF_SCALE);
}

/* kf_read_sdf_nearest */
KF_FN kf_vfloat kf_vread_nearest(KF_HASH_SPACE const kf_hash_entry* entries,
                                 KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                 kf_vfloat px, kf_vfloat py, kf_vfloat pz, kf_vint need,
                                 kf_vblock_cache* cache, kf_vint* found) {
  return kf_vread_sdf_at(entries, voxels, params, KF_VCONVERT_INT(floor(px + 0.5f)),
                         KF_VCONVERT_INT(floor(py + 0.5f)), KF_VCONVERT_INT(floor(pz + 0.5f)), need,
                         cache, found);
}

/* kf_read_sdf_interpolated (the 8 corners in its order, so the index cache sees the same
 * sequence). */
KF_FN kf_vfloat kf_vread_interpolated(KF_HASH_SPACE const kf_hash_entry* entries,
                                      KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                                      kf_vfloat px, kf_vfloat py, kf_vfloat pz, kf_vint need,
                                      kf_vblock_cache* cache) {
  const kf_vfloat fx = floor(px), fy = floor(py), fz = floor(pz);
  const kf_vint x0 = KF_VCONVERT_INT(fx), y0 = KF_VCONVERT_INT(fy), z0 = KF_VCONVERT_INT(fz);
  const kf_vfloat ax = px - fx, ay = py - fy, az = pz - fz;
  kf_vfloat s[8];
  for (int i = 0; i < 8; ++i) {
    kf_vint f;
    s[i] = kf_vread_sdf_at(entries, voxels, params, x0 + (i & 1), y0 + ((i >> 1) & 1),
                           z0 + ((i >> 2) & 1), need, cache, &f);
  }
  const kf_vfloat x00 = s[0] + ax * (s[1] - s[0]), x10 = s[2] + ax * (s[3] - s[2]);
  const kf_vfloat x01 = s[4] + ax * (s[5] - s[4]), x11 = s[6] + ax * (s[7] - s[6]);
  const kf_vfloat y0v = x00 + ay * (x10 - x00), y1v = x01 + ay * (x11 - x01);
  return y0v + az * (y1v - y0v);
}

/* One axis of kf_block_exit_distance: t, or the distance to the next face on that axis when
 * the ray moves along it, if nearer. */
KF_FN kf_vfloat kf_vexit_axis(kf_vfloat t, kf_vfloat p, kf_vfloat d) {
  const float bs = (float)KF_BLOCK_SIZE;
  const kf_vfloat ahead = select((kf_vfloat)0.0f, (kf_vfloat)1.0f, d > 0.0f);
  return select(t, fmin(t, ((floor(p / bs) + ahead) * bs - p) / d), d != 0.0f);
}

/* kf_block_exit_distance */
KF_FN kf_vfloat kf_vblock_exit(kf_vfloat3 p, kf_vfloat3 dir) {
  kf_vfloat t = (kf_vfloat)1e30f;
  t = kf_vexit_axis(t, p.x, dir.x);
  t = kf_vexit_axis(t, p.y, dir.y);
  t = kf_vexit_axis(t, p.z, dir.z);
  return fmax(t, 0.0f) + 0.01f;
}

/* The rays of pixels (x0 + lane, y), lanes past the image's width left out: cast_pixel of
 * raycast.cl for each lane. */
KF_FN void cast_pixels_vector(int x0, int y, KF_HASH_SPACE const kf_hash_entry* entries,
                              KF_VOXEL_SPACE const kf_voxel* voxels, kf_map_params params,
                              kf_pose T_W_C, kf_intrinsics K, __global const float* range_min,
                              __global const float* range_max, int tiles_x, float max_depth_m,
                              __global float4* points) {
  const kf_vint x = x0 + KF_VLANES;
  const kf_vint in_image = x < K.width;
  const kf_vint xc = select((kf_vint)0, x, in_image);
  const kf_vint tile = (y / 8) * tiles_x + xc / 8; /* kRangeTile = 8 */
  kf_vfloat lo, hi;
  KF_VGATHER(lo, range_min, tile);
  KF_VGATHER(hi, range_max, tile);
  kf_vint active = in_image & (lo <= hi);
  const kf_vfloat z_start = KF_MINMAX == 2 ? lo : (kf_vfloat)KF_RAY_NEAR_M;
  const kf_vfloat z_end = KF_MINMAX >= 1 ? hi : (kf_vfloat)max_depth_m;
  /* kf_cast_ray: the ray in voxel units */
  const float inv_voxel = 1.0f / params.voxel_size_m;
  const kf_vfloat u = KF_VCONVERT_FLOAT(xc), v = (kf_vfloat)((float)y);
  /* kf_backproject at z_start and z_end, to the world, to voxel units */
  const kf_vfloat bx_ = (u - K.cx) / K.fx, by_ = (v - K.cy) / K.fy;
  const kf_vfloat3 s_W = kf_vpose_apply(T_W_C, kf_v3(bx_ * z_start, by_ * z_start, z_start));
  const kf_vfloat3 e_W = kf_vpose_apply(T_W_C, kf_v3(bx_ * z_end, by_ * z_end, z_end));
  const kf_vfloat3 start = kf_v3(s_W.x * inv_voxel, s_W.y * inv_voxel, s_W.z * inv_voxel);
  const kf_vfloat3 diff =
      kf_v3(e_W.x * inv_voxel - start.x, e_W.y * inv_voxel - start.y, e_W.z * inv_voxel - start.z);
  const kf_vfloat length = sqrt(kf_vdot3(diff, diff));
  active &= length > 0.0f;
  const kf_vfloat inv_length = 1.0f / length;
  const kf_vfloat3 dir = kf_v3(diff.x * inv_length, diff.y * inv_length, diff.z * inv_length);
  const kf_vfloat dx = dir.x, dy = dir.y, dz = dir.z;
  const float mu_voxels = params.mu_m * inv_voxel;
  kf_vblock_cache cache;
  cache.bx = cache.by = cache.bz = (kf_vint)0x7fffffff;
  cache.ptr = (kf_vint)(-1);
  kf_vfloat px = start.x, py = start.y, pz = start.z;
  kf_vfloat t = 0.0f, sdf = 1.0f;
  kf_vint seen_positive = 0, hit = 0;
  active &= t < length;
  while (any(active)) {
    kf_vint found;
    kf_vfloat s = kf_vread_nearest(entries, voxels, params, px, py, pz, active, &cache, &found);
#if KF_INTERPOLATE
    const kf_vint near_surface = found & (s <= 0.1f) & (s >= -0.5f);
    if (any(near_surface))
      s = select(s,
                 kf_vread_interpolated(entries, voxels, params, px, py, pz, near_surface, &cache),
                 near_surface);
#endif
    sdf = select(sdf, s, active);
    const kf_vint solid = found & (s <= 0.0f);
    const kf_vint hits = active & solid & seen_positive;
    hit |= hits;
    seen_positive |= active & ~solid;
    const kf_vint stepping = active & ~hits;
    const kf_vfloat step =
        select(fmax(s * mu_voxels, 1.0f),
               kf_vblock_exit(kf_v3(px + 0.5f, py + 0.5f, pz + 0.5f), dir), ~found);
    px = select(px, px + dx * step, stepping);
    py = select(py, py + dy * step, stepping);
    pz = select(pz, pz + dz * step, stepping);
    t = select(t, t + step, stepping);
    active = stepping & (t < length);
  }
  /* The crossing lies sdf * mu behind the last sample; Refine re-reads there once more. */
  px += dx * (sdf * mu_voxels);
  py += dy * (sdf * mu_voxels);
  pz += dz * (sdf * mu_voxels);
#if KF_REFINE
  if (any(hit)) {
    kf_vint f;
#if KF_INTERPOLATE
    const kf_vfloat s = kf_vread_interpolated(entries, voxels, params, px, py, pz, hit, &cache);
    (void)f;
#else
    const kf_vfloat s = kf_vread_nearest(entries, voxels, params, px, py, pz, hit, &cache, &f);
#endif
    px += dx * (s * mu_voxels);
    py += dy * (s * mu_voxels);
    pz += dz * (s * mu_voxels);
  }
#endif
  float hit_l[KF_VW], x_l[KF_VW], y_l[KF_VW], z_l[KF_VW];
  KF_VSTORE(select((kf_vfloat)0.0f, (kf_vfloat)1.0f, hit), 0, hit_l);
  KF_VSTORE(px * params.voxel_size_m, 0, x_l);
  KF_VSTORE(py * params.voxel_size_m, 0, y_l);
  KF_VSTORE(pz * params.voxel_size_m, 0, z_l);
  for (int l = 0; l < KF_VW && x0 + l < K.width; ++l)
    points[x0 + l + y * K.width] =
        hit_l[l] > 0.0f ? (float4)(x_l[l], y_l[l], z_l[l], 1.0f) : (float4)(0.0f, 0.0f, 0.0f, 0.0f);
}

#endif /* KF_RAYCAST_VECTOR_H */
