// Ray Casting on the CPU: one task per row of range-image tiles; its rays, tile by tile (rays
// of one tile cross the same blocks), are set up and then marched a vector of rays at a time
// on the active SIMD target (cpu_ray_batch.hpp). The result is exactly what shared/raycast.h's
// kf_cast_ray returns.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"
#include "knobfusion/backend/shared_conversions.hpp"

namespace kf {

void cpu_cast_rays(const TsdfMap& map, const CpuBlockIndex& index, const RangeImage& range,
                   const PinholeIntrinsics& K, const Pose& T_W_C, const RaycastSettings& settings,
                   RaycastResult& out) {
  const kf_map_params params = map.params();
  const kf_pose T = to_kf_pose(T_W_C);
  const kf_intrinsics Kk = to_kf_intrinsics(K);
  const kf_ray_knobs knobs{settings.interpolate ? 1 : 0, settings.refine ? 1 : 0, 1};
  const bool batched = map.config().num_blocks <= cpu::kMaxBatchedBlocks;
  const cpu::BlockLookup lookup{index.entries(), index.params(), index.grid()};
  out.K = K;
  out.T_W_C = T_W_C;
  // Every pixel is written below: no need to clear a buffer of the right size.
  if (out.points_W.width() != K.width || out.points_W.height() != K.height)
    out.points_W.resize(K.width, K.height, Float4{});
  Float4* points = out.points_W.data();

  tbb::parallel_for(
      tbb::blocked_range<int>(0, range.tiles_y, 1), [&](const tbb::blocked_range<int>& tile_rows) {
        cpu::VoxelReader reader(index.entries(), index.params(), map.voxels());
        thread_local cpu::RayQueue queue;  // keeps its arrays from one task to the next
        for (int ty = tile_rows.begin(); ty < tile_rows.end(); ++ty) {
          queue.reset(kRangeTile * K.width);
          for (int tx = 0; tx < range.tiles_x; ++tx) {
            const std::size_t tile = static_cast<std::size_t>(ty) * range.tiles_x + tx;
            const float lo = range.min_z_m[tile], hi = range.max_z_m[tile];
            const int x0 = tx * kRangeTile, x1 = std::min(K.width, x0 + kRangeTile);
            const int y0 = ty * kRangeTile, y1 = std::min(K.height, y0 + kRangeTile);
            if (!(lo <= hi)) {  // no visible block projects here
              for (int y = y0; y < y1; ++y)
                std::fill(points + y * K.width + x0, points + y * K.width + x1, Float4{});
              continue;
            }
            const float z_start = settings.minmax == 2 ? lo : 0.05f;
            const float z_end = settings.minmax >= 1 ? hi : settings.max_depth_m;
            cpu::queue_rays(queue, params, T, Kk, x0, x1, y0, y1, z_start, z_end, points);
          }
          if (batched)
            cpu::march_rays(queue, reader, lookup, map.voxels(), params, knobs, points);
          else
            cpu::march_rays_scalar(queue, reader, params, knobs, points);
        }
      });
}

void cpu_cast_rays(const TsdfMap& map, const RangeImage& range, const PinholeIntrinsics& K,
                   const Pose& T_W_C, const RaycastSettings& settings, RaycastResult& out) {
  CpuBlockIndex index;
  index.rebuild(map);
  cpu_cast_rays(map, index, range, K, T_W_C, settings, out);
}

}  // namespace kf
