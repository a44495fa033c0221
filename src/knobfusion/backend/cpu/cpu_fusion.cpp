// Depth Fusion on the CPU: one task per run of visible blocks. Per voxel the arithmetic is
// shared/tsdf_update.h's (kf_voxel_pixel, kf_tsdf_accepts, kf_tsdf_update; colour, when fused,
// kf_color_update). The SIMD targets run the lane form of the block loop
// (cpu_fusion_lanes.cpp, Highway, dispatched at run time once per run of blocks), which leaves
// every voxel bit for bit as the scalar loop here does; the scalar target (KF_SIMD=scalar) runs
// this loop, the reference, one voxel at a time as the OpenCL kernel states it.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "knobfusion/backend/cpu/cpu_fusion_lanes.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/simd_target.hpp"
#include "knobfusion/shared/combined.h"
#include "knobfusion/shared/tsdf_update.h"

namespace kf {

namespace {

// The loop as the OpenCL kernel states it, one voxel at a time.
void fuse_block(const FusionInputs& in, const kf_hash_entry& e, kf_voxel* block, kf_voxel_rgb* rgb,
                const KeySink& sink) {
  const int vx0 = e.x * KF_BLOCK_SIZE, vy0 = e.y * KF_BLOCK_SIZE, vz0 = e.z * KF_BLOCK_SIZE;
  for (int z = 0; z < KF_BLOCK_SIZE; ++z)
    for (int y = 0; y < KF_BLOCK_SIZE; ++y)
      for (int x = 0; x < KF_BLOCK_SIZE; ++x) {
        const kf_float3 p_W = kf_f3(static_cast<float>(vx0 + x) * in.voxel_m,
                                    static_cast<float>(vy0 + y) * in.voxel_m,
                                    static_cast<float>(vz0 + z) * in.voxel_m);
        float z_C;
        const int pixel = kf_voxel_pixel(in.K, in.T_C_W, p_W, &z_C);
        if (pixel < 0) continue;
        const float d = in.depth[pixel];
        if (!kf_tsdf_accepts(d, z_C, in.mu_m)) continue;
        const int local = kf_voxel_linear(x, y, z);
        block[local] = kf_tsdf_update(block[local], d - z_C, in.mu_m, in.max_weight);
        if (rgb != nullptr) fuse_color(in, rgb, local, pixel, d - z_C);
        if (sink.keys != nullptr && kf_combined_candidate(d - z_C, in.mu_m))
          sink.keep(pixel,
                    kf_combined_key(block[local].sdf, kf_combined_voxel_id_of(sink.slot, local)));
      }
}

FusionInputs fusion_inputs(const TsdfMap& map, const MapFrame& frame) {
  const kf_map_params params = map.params();
  FusionInputs in;
  in.T_C_W = to_kf_pose(frame.T_W_C.inverse());
  in.K = to_kf_intrinsics(frame.K);
  in.depth = frame.depth_m->data();
  in.color = frame.color != nullptr ? frame.color->data() : nullptr;
  in.voxel_m = params.voxel_size_m;
  in.mu_m = params.mu_m;
  in.max_weight = params.max_weight;
  return in;
}

// Fuses the blocks of `slots`; with `key_buffers`, each thread also keeps its own smallest
// Combined key per pixel.
void fuse_blocks(TsdfMap& map, const std::vector<int>& slots, const FusionInputs& in,
                 tbb::enumerable_thread_specific<std::vector<std::uint64_t>>* key_buffers,
                 std::size_t pixels) {
  kf_voxel_rgb* colors = in.color != nullptr ? map.colors() : nullptr;
  const bool scalar = simd_use_scalar();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, slots.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      KeySink sink;
                      if (key_buffers != nullptr) {
                        std::vector<std::uint64_t>& mine = key_buffers->local();
                        if (mine.size() != pixels) mine.assign(pixels, KF_COMBINED_NO_KEY);
                        sink.keys = mine.data();
                      }
                      if (!scalar) {
                        const FusionBlocks blocks{map.entries(), slots.data() + range.begin(),
                                                  range.size(), map.voxels(), colors};
                        fuse_blocks_lanes(in, blocks, sink.keys);
                        return;
                      }
                      for (std::size_t i = range.begin(); i < range.end(); ++i) {
                        const kf_hash_entry e = map.entries()[slots[i]];
                        kf_voxel_rgb* rgb =
                            colors != nullptr
                                ? colors + static_cast<std::size_t>(e.ptr) * KF_BLOCK_VOXELS
                                : nullptr;
                        sink.slot = slots[i];
                        fuse_block(in, e, map.block(e.ptr), rgb, sink);
                      }
                    });
}

}  // namespace

void cpu_integrate_blocks(TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame) {
  fuse_blocks(map, slots, fusion_inputs(map, frame), nullptr, 0);
}

void cpu_integrate_blocks_with_keys(
    TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame,
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>>& thread_keys,
    std::vector<std::uint64_t>& keys) {
  const std::size_t pixels = static_cast<std::size_t>(frame.K.width) * frame.K.height;
  for (std::vector<std::uint64_t>& mine : thread_keys) mine.assign(pixels, KF_COMBINED_NO_KEY);
  fuse_blocks(map, slots, fusion_inputs(map, frame), &thread_keys, pixels);
  // The minimum is the same whichever thread saw which voxel: merge the threads' keys.
  keys.assign(pixels, KF_COMBINED_NO_KEY);
  for (const std::vector<std::uint64_t>& mine : thread_keys)
    for (std::size_t i = 0; i < pixels; ++i) keys[i] = std::min(keys[i], mine[i]);
}

}  // namespace kf
