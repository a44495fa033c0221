// The model's colour at the ray cast's surface points: shared/voxel_access.h's
// kf_read_color_interpolated per pixel, rows in parallel, the blocks looked up in the compact
// index (cpu_block_index.hpp) rather than the map's room-sized table.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/shared/voxel_access.h"

namespace kf {

void cpu_sample_model_colors(const TsdfMap& map, const CpuBlockIndex& index, RaycastResult& model) {
  require_map_color(map);
  const int width = model.points_W.width(), height = model.points_W.height();
  if (model.colors.width() != width || model.colors.height() != height)
    model.colors.resize(width, height);
  const kf_map_params params = index.params();
  const float inv_voxel = 1.0f / params.voxel_size_m;
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    kf_block_cache cache = kf_block_cache_init();
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const Float4* points = model.points_W.data() + static_cast<std::size_t>(y) * width;
      Float4* colors = model.colors.data() + static_cast<std::size_t>(y) * width;
      for (int x = 0; x < width; ++x) {
        kf_float3 rgb;
        const Float4 p = points[x];
        colors[x] =
            p.w > 0 && kf_read_color_interpolated(
                           index.entries(), map.colors(), params,
                           kf_f3(p.x * inv_voxel, p.y * inv_voxel, p.z * inv_voxel), &cache, &rgb)
                ? Float4{rgb.x, rgb.y, rgb.z, 1.0f}
                : Float4{};
      }
    }
  });
}

}  // namespace kf
