#pragma once
// The ray march of shared/raycast.h's kf_cast_ray, restated for the CPU with cheaper voxel
// access and the same float operations in the same order, so that it returns the very same
// bits (tests/unit/cpu_backend checks this against kf_cast_ray itself). What differs is only
// how a voxel is found:
//   - blocks are looked up in a CpuBlockIndex (a table that stays in L2) through a two-entry
//     cache, so the nearest read and the trilinear reads of the next block do not evict each
//     other;
//   - a trilinear read whose 8 voxels lie in one block (7 in 8 per axis) costs one lookup and
//     8 loads at fixed offsets;
//   - integer block / local coordinates by shift and mask (floor division for negatives too).
#include "knobfusion/backend/cpu/cpu_block_index.hpp"
#include "knobfusion/shared/raycast.h"

namespace kf::cpu {

// Where the vector march looks blocks up: a CpuBlockIndex's hash table (entries, params) and,
// when it has one, its dense grid (the same answers, cheaper).
struct BlockLookup {
  const kf_hash_entry* entries;
  kf_map_params params;
  BlockGrid grid;
};

class VoxelReader {
 public:
  VoxelReader(const kf_hash_entry* entries, kf_map_params params, const kf_voxel* voxels)
      : entries_(entries), params_(params), voxels_(voxels) {}

  // The 512 voxels of block (bx, by, bz), or null when it is not allocated.
  const kf_voxel* block(int bx, int by, int bz) {
    for (int i = 0; i < 2; ++i)
      if (key_[i][0] == bx && key_[i][1] == by && key_[i][2] == bz) return block_[i];
    const int ptr = kf_find_block(entries_, params_, bx, by, bz);
    const kf_voxel* b = ptr < 0 ? nullptr : voxels_ + static_cast<long>(ptr) * KF_BLOCK_VOXELS;
    victim_ ^= 1;
    key_[victim_][0] = bx;
    key_[victim_][1] = by;
    key_[victim_][2] = bz;
    block_[victim_] = b;
    return b;
  }

  // Tells the cache that block (bx, by, bz) has pool index ptr (-1: not allocated), as a
  // lookup would, so that reads in it need none.
  void prime(int bx, int by, int bz, int ptr) {
    for (int i = 0; i < 2; ++i)
      if (key_[i][0] == bx && key_[i][1] == by && key_[i][2] == bz) return;
    victim_ ^= 1;
    key_[victim_][0] = bx;
    key_[victim_][1] = by;
    key_[victim_][2] = bz;
    block_[victim_] = ptr < 0 ? nullptr : voxels_ + static_cast<long>(ptr) * KF_BLOCK_VOXELS;
  }

  static int local_index(int vx, int vy, int vz) {
    return kf_voxel_linear(vx & (KF_BLOCK_SIZE - 1), vy & (KF_BLOCK_SIZE - 1),
                           vz & (KF_BLOCK_SIZE - 1));
  }

  // kf_read_voxel's sdf: the stored value, or the empty voxel's where no block is allocated.
  short voxel_sdf(int vx, int vy, int vz, int* found) {
    const kf_voxel* b = block(vx >> 3, vy >> 3, vz >> 3);
    *found = b != nullptr;
    return b != nullptr ? b[local_index(vx, vy, vz)].sdf : static_cast<short>(KF_SDF_EMPTY);
  }

  // = kf_read_sdf_nearest.
  float nearest(kf_float3 p, int* found) {
    return kf_sdf_to_float(voxel_sdf(static_cast<int>(KF_FLOOR(p.x + 0.5f)),
                                     static_cast<int>(KF_FLOOR(p.y + 0.5f)),
                                     static_cast<int>(KF_FLOOR(p.z + 0.5f)), found));
  }

  // kf_read_sdf_interpolated's blend of the 8 voxels s[] around p (x fastest).
  static float trilinear(const float s[8], float ax, float ay, float az) {
    const float x00 = s[0] + ax * (s[1] - s[0]), x10 = s[2] + ax * (s[3] - s[2]);
    const float x01 = s[4] + ax * (s[5] - s[4]), x11 = s[6] + ax * (s[7] - s[6]);
    const float y0v = x00 + ay * (x10 - x00), y1v = x01 + ay * (x11 - x01);
    return y0v + az * (y1v - y0v);
  }

  // Whether the 8 voxels around p lie in one block (the block of floor(p)).
  static bool corners_in_one_block(kf_float3 p) {
    constexpr int kLast = KF_BLOCK_SIZE - 1;
    return (static_cast<int>(KF_FLOOR(p.x)) & kLast) != kLast &&
           (static_cast<int>(KF_FLOOR(p.y)) & kLast) != kLast &&
           (static_cast<int>(KF_FLOOR(p.z)) & kLast) != kLast;
  }

  // interpolated(p) where corners_in_one_block(p) and b is that block (non-null).
  static float interpolated_in_block(const kf_voxel* b, kf_float3 p) {
    const float fx = KF_FLOOR(p.x), fy = KF_FLOOR(p.y), fz = KF_FLOOR(p.z);
    const kf_voxel* c =
        b + local_index(static_cast<int>(fx), static_cast<int>(fy), static_cast<int>(fz));
    constexpr int kY = KF_BLOCK_SIZE, kZ = KF_BLOCK_SIZE * KF_BLOCK_SIZE;
    constexpr int kOffsets[8] = {0, 1, kY, kY + 1, kZ, kZ + 1, kZ + kY, kZ + kY + 1};
    float s[8];
    for (int i = 0; i < 8; ++i) s[i] = kf_sdf_to_float(c[kOffsets[i]].sdf);
    return trilinear(s, p.x - fx, p.y - fy, p.z - fz);
  }

  // = kf_read_sdf_interpolated.
  float interpolated(kf_float3 p, int* found) {
    const float fx = KF_FLOOR(p.x), fy = KF_FLOOR(p.y), fz = KF_FLOOR(p.z);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy), z0 = static_cast<int>(fz);
    if (corners_in_one_block(p)) {
      const kf_voxel* b = block(x0 >> 3, y0 >> 3, z0 >> 3);
      *found = b != nullptr;
      if (b != nullptr) return interpolated_in_block(b, p);
      const float e = kf_sdf_to_float(KF_SDF_EMPTY);
      const float s[8] = {e, e, e, e, e, e, e, e};
      return trilinear(s, p.x - fx, p.y - fy, p.z - fz);
    }
    float s[8];
    int any = 0;
    for (int i = 0; i < 8; ++i) {
      int f;
      s[i] = kf_sdf_to_float(voxel_sdf(x0 + (i & 1), y0 + ((i >> 1) & 1), z0 + ((i >> 2) & 1), &f));
      any |= f;
    }
    *found = any;
    return trilinear(s, p.x - fx, p.y - fy, p.z - fz);
  }

 private:
  const kf_hash_entry* entries_;
  kf_map_params params_;
  const kf_voxel* voxels_;
  int key_[2][3] = {{0x7fffffff, 0x7fffffff, 0x7fffffff}, {0x7fffffff, 0x7fffffff, 0x7fffffff}};
  const kf_voxel* block_[2] = {nullptr, nullptr};
  int victim_ = 0;
};

// kf_cast_ray's march, split in its three phases so that the batched march (cpu_ray_batch)
// shares the first and the last with this scalar one.
struct Ray {
  kf_float3 start, dir;  // voxel units
  float length;          // of the march, voxel units
};

// kf_cast_ray's set-up; false when the ray has no length (kf_cast_ray returns 0).
inline bool ray_setup(kf_map_params params, kf_pose T_W_C, kf_intrinsics K, float u, float v,
                      float z_start, float z_end, Ray* ray) {
  const float inv_voxel = 1.0f / params.voxel_size_m;
  const kf_float3 s_W = kf_pose_apply(T_W_C, kf_backproject(K, u, v, z_start));
  const kf_float3 e_W = kf_pose_apply(T_W_C, kf_backproject(K, u, v, z_end));
  ray->start = kf_scale3(s_W, inv_voxel);
  const kf_float3 diff = kf_sub3(kf_scale3(e_W, inv_voxel), ray->start);
  ray->length = kf_length3(diff);
  if (!(ray->length > 0.0f)) return false;
  ray->dir = kf_scale3(diff, 1.0f / ray->length);
  return true;
}

inline float mu_in_voxels(kf_map_params params) {
  return params.mu_m * (1.0f / params.voxel_size_m);  // InfiniTAM's stepScale
}

// kf_cast_ray after the march stopped at p with sdf <= 0: the surface point (world, metres).
inline kf_float3 ray_finish(VoxelReader& reader, kf_map_params params, kf_ray_knobs knobs,
                            kf_float3 dir, kf_float3 p, float sdf) {
  const float mu_voxels = mu_in_voxels(params);
  p = kf_add3(p, kf_scale3(dir, sdf * mu_voxels));
  if (knobs.refine) {
    int found;
    sdf = knobs.interpolate ? reader.interpolated(p, &found) : reader.nearest(p, &found);
    p = kf_add3(p, kf_scale3(dir, sdf * mu_voxels));
  }
  return kf_scale3(p, params.voxel_size_m);
}

// kf_cast_ray's march of a set-up ray: 1 and the surface point (world, metres) on a hit.
inline int march_ray(VoxelReader& reader, kf_map_params params, kf_ray_knobs knobs, const Ray& ray,
                     kf_float3* p_W) {
  const kf_float3 dir = ray.dir;
  const float mu_voxels = mu_in_voxels(params);
  kf_float3 p = ray.start;
  float t = 0.0f;
  float sdf = 1.0f;
  int seen_positive = 0;
  while (t < ray.length) {
    int found;
    sdf = reader.nearest(p, &found);
    float step;
    if (!found) {
      seen_positive = 1;
      step = kf_block_exit_distance(kf_add3(p, kf_f3(0.5f, 0.5f, 0.5f)), dir);
    } else {
      if (knobs.interpolate && sdf <= 0.1f && sdf >= -0.5f) sdf = reader.interpolated(p, &found);
      if (sdf <= 0.0f) {
        if (seen_positive) {
          *p_W = ray_finish(reader, params, knobs, dir, p, sdf);
          return 1;
        }
      } else {
        seen_positive = 1;
      }
      step = KF_FMAX(sdf * mu_voxels, 1.0f);
    }
    p = kf_add3(p, kf_scale3(dir, step));
    t += step;
  }
  return 0;
}

// = kf_cast_ray (with the index cache: it changes no result).
inline int cast_ray(VoxelReader& reader, kf_map_params params, kf_pose T_W_C, kf_intrinsics K,
                    float u, float v, float z_start, float z_end, kf_ray_knobs knobs,
                    kf_float3* p_W) {
  Ray ray;
  return ray_setup(params, T_W_C, K, u, v, z_start, z_end, &ray) &&
         march_ray(reader, params, knobs, ray, p_W);
}

}  // namespace kf::cpu
