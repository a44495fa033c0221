#include "knobfusion/map/map_config.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/shared/types.h"

namespace kf {

void MapConfig::validate() const {
  auto fail = [](const std::string& what) { throw Error("map config: " + what); };
  if (!(voxel_size_m > 0.f)) fail(fmt::format("voxel_size_m must be > 0 (got {})", voxel_size_m));
  if (!(mu_m >= voxel_size_m))
    fail(fmt::format("mu_m ({}) must be at least one voxel ({})", mu_m, voxel_size_m));
  if (max_weight < 1 || max_weight > 255)
    fail(fmt::format("max_weight must be in [1, 255] (got {})", max_weight));
  if (num_buckets < 1 || (num_buckets & (num_buckets - 1)) != 0)
    fail(fmt::format("num_buckets must be a power of two (got {})", num_buckets));
  if (excess_size < 0) fail(fmt::format("excess_size must be >= 0 (got {})", excess_size));
  if (num_blocks < 1) fail(fmt::format("num_blocks must be >= 1 (got {})", num_blocks));
  if (combined_splat_radius_px < 0 || combined_splat_radius_px > 8)
    fail(fmt::format("combined_splat_radius_px must be in [0, 8] (got {})",
                     combined_splat_radius_px));
  // Block coordinates are shorts in the hash entries.
  const double extent_m = 32767.0 * KF_BLOCK_SIZE * voxel_size_m;
  if (extent_m < 10.0)
    fail(fmt::format("voxel_size_m {} leaves a map of only {} m", voxel_size_m, extent_m));
}

std::size_t MapConfig::voxel_pool_bytes() const {
  return static_cast<std::size_t>(num_blocks) * KF_BLOCK_VOXELS * sizeof(kf_voxel);
}

}  // namespace kf
