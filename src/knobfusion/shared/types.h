/* Plain data shared between host and device: identical layout in C++ and OpenCL C. */
#ifndef KF_SHARED_TYPES_H
#define KF_SHARED_TYPES_H

#include "knobfusion/shared/platform.h"

/* 8x8x8 voxels per block (InfiniTAM's SDF_BLOCK_SIZE); a compile-time constant everywhere. */
#define KF_BLOCK_SIZE 8
#define KF_BLOCK_VOXELS 512
/* sdf is stored as a fixed-point fraction of mu in a short: value / 32767 in [-1, 1]. */
#define KF_SDF_SCALE 32767.0f
#define KF_SDF_EMPTY 32767
/* A hash entry whose ptr is KF_ENTRY_EMPTY holds no block. */
#define KF_ENTRY_EMPTY (-1)

typedef struct {
  float x, y, z;
} kf_float3;

/* Point and normal maps hold world-frame vectors as float4 (x, y, z, w): w > 0 valid. */
typedef struct {
  float x, y, z, w;
} kf_float4;

/* A rigid transform as a row-major 3x4 matrix [R | t]: p' = R p + t. */
typedef struct {
  float m[12];
} kf_pose;

typedef struct {
  float fx, fy, cx, cy;
  int width, height;
} kf_intrinsics;

/* One hash-table slot (Niessner et al. 2013; InfiniTAM's ITMHashEntry): the block position in
 * block units, the offset+1 of the next entry of this bucket's chain in the excess list
 * (0 = end of chain), and the block's index in the voxel pool (KF_ENTRY_EMPTY = unused). */
typedef struct {
  short x, y, z, pad;
  int offset;
  int ptr;
} kf_hash_entry;

/* The paper's voxel: {short sdf; uchar w}; the pad byte makes the size 4 on every device. */
typedef struct {
  short sdf;
  kf_uchar w;
  kf_uchar pad;
} kf_voxel;

/* Optional colour of a voxel, kept in a parallel array so the depth-only kernels stay lean. */
typedef struct {
  kf_uchar r, g, b, w;
} kf_voxel_rgb;

/* Constants of one map, passed to every kernel. */
typedef struct {
  float voxel_size_m;
  float mu_m;          /* truncation distance */
  int max_weight;      /* weights are capped here */
  kf_uint bucket_mask; /* number of buckets - 1 (a power of two) */
  int num_buckets;
  int excess_size;
} kf_map_params;

KF_FN kf_float3 kf_f3(float x, float y, float z) {
  kf_float3 r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
KF_FN kf_float3 kf_add3(kf_float3 a, kf_float3 b) {
  return kf_f3(a.x + b.x, a.y + b.y, a.z + b.z);
}
KF_FN kf_float3 kf_sub3(kf_float3 a, kf_float3 b) {
  return kf_f3(a.x - b.x, a.y - b.y, a.z - b.z);
}
KF_FN kf_float3 kf_scale3(kf_float3 a, float s) {
  return kf_f3(a.x * s, a.y * s, a.z * s);
}
KF_FN float kf_dot3(kf_float3 a, kf_float3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
KF_FN kf_float3 kf_cross3(kf_float3 a, kf_float3 b) {
  return kf_f3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
KF_FN float kf_length3(kf_float3 a) {
  return KF_SQRT(kf_dot3(a, a));
}
KF_FN kf_float3 kf_normalize3(kf_float3 a) {
  const float len = kf_length3(a);
  return len > 0.0f ? kf_scale3(a, 1.0f / len) : a;
}

KF_FN kf_float3 kf_pose_apply(kf_pose T, kf_float3 p) {
  return kf_f3(T.m[0] * p.x + T.m[1] * p.y + T.m[2] * p.z + T.m[3],
               T.m[4] * p.x + T.m[5] * p.y + T.m[6] * p.z + T.m[7],
               T.m[8] * p.x + T.m[9] * p.y + T.m[10] * p.z + T.m[11]);
}
KF_FN kf_float3 kf_pose_rotate(kf_pose T, kf_float3 v) {
  return kf_f3(T.m[0] * v.x + T.m[1] * v.y + T.m[2] * v.z,
               T.m[4] * v.x + T.m[5] * v.y + T.m[6] * v.z,
               T.m[8] * v.x + T.m[9] * v.y + T.m[10] * v.z);
}

#endif /* KF_SHARED_TYPES_H */
