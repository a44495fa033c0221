#pragma once
// Depth Fusion's inputs and the lane form of its block loop (cpu_fusion_lanes.cpp, compiled for
// every Highway target), shared with cpu_fusion.cpp, which holds the scalar reference loop and
// picks between the two (core/simd_target.hpp).
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "knobfusion/core/image.hpp"
#include "knobfusion/shared/tsdf_update.h"

namespace kf {

struct FusionInputs {
  kf_pose T_C_W;
  kf_intrinsics K;
  const float* depth;
  const Rgb8* color;  // null: depth only
  float voxel_m, mu_m;
  int max_weight;
};

// Where the Combined kernel's selection keys go (keys == nullptr: plain fusion): the smallest
// key per pixel (shared/combined.h), kept in a per-thread buffer, so no atomics are needed.
struct KeySink {
  std::uint64_t* keys = nullptr;
  int slot = 0;
  void keep(int pixel, std::uint64_t key) const {
    std::uint64_t& k = keys[pixel];
    k = std::min(k, key);
  }
};

// The colour update of one accepted voxel (kf_color_update; it leaves voxels with
// |eta| >= mu / 2 as they are).
inline void fuse_color(const FusionInputs& in, kf_voxel_rgb* rgb, int local, int pixel, float eta) {
  const Rgb8 c = in.color[pixel];
  rgb[local] = kf_color_update(rgb[local], eta, in.mu_m, c.r, c.g, c.b, in.max_weight);
}

// A run of blocks to fuse: the hash slots, the map's entries, voxel pool and colour pool
// (colors == nullptr: depth only).
struct FusionBlocks {
  const kf_hash_entry* entries;
  const int* slots;
  std::size_t count;
  kf_voxel* voxels;
  kf_voxel_rgb* colors;
};

// Fuses `blocks` with the lane code of the active SIMD target (one dispatch per run), each lane
// doing the scalar loop's float operations in its order: the same bits as that loop.
void fuse_blocks_lanes(const FusionInputs& in, const FusionBlocks& blocks, std::uint64_t* keys);

}  // namespace kf
