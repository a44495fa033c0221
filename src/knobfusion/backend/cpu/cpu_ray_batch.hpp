#pragma once
// Many rays marched at once: a vector of rays shares one set of vector registers, a lane per
// ray (16 on AVX-512, 8 on AVX2, 4 on SSE4: Highway lane code compiled for every target and
// chosen at run time, core/simd_target.hpp), each lane doing exactly the float operations of
// cpu_ray_march.hpp's scalar march (same operations, same order: IEEE add, mul, div, floor and
// compare are the same in a lane as in a scalar register), so the results are the same bits on
// every target. A single ray's march is one long dependency chain (read -> step -> next
// position -> read); 64 independent chains (lane groups stepped phase by phase) keep the core
// busy instead. Lanes that finish are refilled from the queue. Block lookups and trilinear
// reads are done in lanes too (cpu_ray_lanes-inl.h); lanes that need a trilinear read wait for
// half the lanes to need one, hits are finished (refine) a vector at a time at the end. A
// waiting lane's position does not change, so its results do not either. With the `scalar`
// SIMD target every ray takes the scalar march (march_rays_scalar, the reference).
#include <vector>

#include "knobfusion/backend/cpu/cpu_ray_march.hpp"
#include "knobfusion/backend/raycast_types.hpp"

namespace kf::cpu {

// Floats of the widest vector of any target (AVX-512): the slack behind the last ray.
inline constexpr int kQueueSlack = 16;

// Rays set up for marching, structure of arrays (ray k's fields at index k: loaded into lanes
// by march_rays). The arrays keep their size between uses; `count` rays are queued.
struct RayQueue {
  std::vector<float> sx, sy, sz, dx, dy, dz, length;
  std::vector<int> pixel;
  int count = 0;

  // Empties the queue, with room for `capacity` rays and kQueueSlack more (the lane set-up
  // stores whole vectors).
  void reset(int capacity);
  void push(const Ray& ray, int pixel_index);
  std::size_t size() const { return static_cast<std::size_t>(count); }
};

// kf_cast_ray's set-up (ray_setup) for the pixels [x0, x1) x [y0, y1) between camera depths
// z_start and z_end: rays with a length are queued (the queue must have room for all), the
// others get out[pixel] = 0. A vector of pixels at a time (unless the SIMD target is scalar),
// the same bits as queue_rays_scalar.
void queue_rays(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K, int x0,
                int x1, int y0, int y1, float z_start, float z_end, Float4* out);
// The same one pixel at a time (the reference; what queue_rays does on the scalar target).
void queue_rays_scalar(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K,
                       int x0, int x1, int y0, int y1, float z_start, float z_end, Float4* out);

// Marches every ray of `queue` and writes out[pixel] (Float4{p_W, 1} on a hit, zero else).
// `reader` serves the scalar parts and must read the same map as `lookup` / `voxels`; the
// pool must hold fewer than kMaxBatchedBlocks blocks (32-bit gather offsets).
void march_rays(const RayQueue& queue, VoxelReader& reader, const BlockLookup& lookup,
                const kf_voxel* voxels, kf_map_params params, kf_ray_knobs knobs, Float4* out);

inline constexpr int kMaxBatchedBlocks = 1 << 22;

// The scalar march for each ray of the queue (the reference; what march_rays does on the
// scalar SIMD target).
void march_rays_scalar(const RayQueue& queue, VoxelReader& reader, kf_map_params params,
                       kf_ray_knobs knobs, Float4* out);

}  // namespace kf::cpu
