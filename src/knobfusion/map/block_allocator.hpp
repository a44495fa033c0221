#pragma once
// Allocation and visibility for one depth frame (InfiniTAM v2's AllocateSceneFromDepth, on the
// CPU for every backend as in the paper): every block that the segment [d - mu, d + mu] of a
// pixel's ray passes through is allocated; the visible list is those blocks plus the blocks
// visible in the previous frame that still project into the image.
#include <cstdint>
#include <vector>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/map/allocation_stats.hpp"
#include "knobfusion/map/tsdf_map.hpp"

namespace kf {

class BlockAllocator {
 public:
  explicit BlockAllocator(const TsdfMap& map);

  // Allocates the blocks `depth_m` needs (0 = no reading) and rebuilds the visible list.
  AllocationStats allocate(TsdfMap& map, const DepthImage& depth_m, const PinholeIntrinsics& K,
                           const Pose& T_W_C);

  // Rebuilds the visible list for a view without allocating (ray casting from another pose).
  void find_visible(const TsdfMap& map, const PinholeIntrinsics& K, const Pose& T_W_C);

  // Hash slots of the visible blocks, in no particular order.
  const std::vector<int>& visible_slots() const { return visible_slots_; }
  // Forgets the visible list (after the map was reset).
  void reset();
  // Makes `slots` the visible list, as if the frame that listed them had just been allocated
  // (a loaded map goes on with its last frame's list).
  void restore_visible(std::vector<int> slots);

 private:
  void begin_frame();
  bool mark_visible(int slot);
  void add_still_visible(const TsdfMap& map, const std::vector<int>& previous,
                         const PinholeIntrinsics& K, const Pose& T_W_C);

  std::vector<std::uint32_t> visible_stamp_;  // per hash slot: the last frame it was listed in
  std::uint32_t frame_ = 0;
  std::vector<int> visible_slots_;
};

// Whether any corner of block b projects into the image in front of the camera (InfiniTAM's
// checkBlockVisibility).
bool block_in_view(const Eigen::Vector3i& b, float voxel_size_m, const PinholeIntrinsics& K,
                   const Eigen::Matrix3f& R_C_W, const Eigen::Vector3f& t_C_W);

}  // namespace kf
