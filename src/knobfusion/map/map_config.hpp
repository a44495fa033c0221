#pragma once
// Sizes and constants of a voxel-block-hash TSDF map. Defaults follow the paper (1 cm voxels,
// mu 2 cm, max weight 100, 8x8x8 blocks); the tables are larger than the paper's SoC-sized
// 0x10000 so that a whole room fits at 1 cm.
#include <cstdint>
#include <string>

namespace kf {

struct MapConfig {
  float voxel_size_m = 0.01f;
  float mu_m = 0.02f;  // truncation distance
  int max_weight = 100;
  int num_buckets = 0x80000;  // power of two
  int excess_size = 0x20000;  // overflow entries for colliding blocks
  int num_blocks = 0x20000;   // voxel-block pool (512 voxels each, 4 bytes a voxel)
  bool with_color = false;
  // The Combined kernel's post-pass: 0 = the paper's one-pixel hole fill; > 0 = footprint
  // splatting of the selected voxels up to this radius in pixels (shared/combined.h).
  int combined_splat_radius_px = 3;

  // Throws kf::Error naming the field when a value is unusable.
  void validate() const;
  std::size_t voxel_pool_bytes() const;
};

}  // namespace kf
