#pragma once
// The voxel-block-hash TSDF map in host memory: hash table (buckets + excess list), voxel-block
// pool, optional colour pool. Plain arrays of the shared/ structs, so a device backend can
// mirror them buffer for buffer. Allocation is sequential (find_or_insert); reads are
// thread-safe while nothing inserts.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "knobfusion/map/map_config.hpp"
#include "knobfusion/shared/hashing.h"

namespace kf {

enum class InsertResult { kFound, kAllocated, kPoolFull, kExcessFull };

class TsdfMap {
 public:
  explicit TsdfMap(const MapConfig& config);

  const MapConfig& config() const { return config_; }
  kf_map_params params() const { return params_; }

  int entry_count() const { return static_cast<int>(entries_.size()); }
  const kf_hash_entry* entries() const { return entries_.data(); }
  kf_voxel* voxels() { return voxels_.get(); }
  const kf_voxel* voxels() const { return voxels_.get(); }
  kf_voxel_rgb* colors() { return colors_.get(); }
  const kf_voxel_rgb* colors() const { return colors_.get(); }
  // The 512 voxels of pool block `ptr`.
  kf_voxel* block(int ptr) {
    return voxels_.get() + static_cast<std::size_t>(ptr) * KF_BLOCK_VOXELS;
  }
  const kf_voxel* block(int ptr) const {
    return voxels_.get() + static_cast<std::size_t>(ptr) * KF_BLOCK_VOXELS;
  }

  // Hash slot holding block b, or -1.
  int find_slot(const Eigen::Vector3i& b) const;
  // Pool index of block b, or -1.
  int find_block(const Eigen::Vector3i& b) const;
  // Finds block b or allocates it (voxels set to empty); *slot receives its hash slot when the
  // result is kFound or kAllocated. Not thread-safe.
  InsertResult find_or_insert(const Eigen::Vector3i& b, int* slot);

  int allocated_blocks() const { return next_block_; }
  int used_excess_entries() const { return next_excess_; }
  // Every slot that holds a block, in slot order.
  std::vector<int> allocated_slots() const;
  // Empties the map (all blocks freed).
  void reset();
  // Makes this map a copy of `other` (same configuration required; throws kf::Error
  // otherwise). Marks everything changed (Changes::reset) so device mirrors re-upload.
  void copy_from(const TsdfMap& other);
  // Replaces the contents with a saved map's (map_file.cpp validates it first): the whole hash
  // table, the first `blocks` pool blocks' voxels (and colours when the map has them), and
  // `used_excess` excess entries in use. Marks everything changed, as copy_from.
  void restore(std::vector<kf_hash_entry> entries, const kf_voxel* voxels,
               const kf_voxel_rgb* colors, int blocks, int used_excess);

  // Slots written and pool blocks allocated since the last take_changes(): what a device
  // mirror must upload (a few per frame, never the whole table).
  struct Changes {
    bool reset = false;  // the whole map was emptied: re-upload everything
    std::vector<int> slots;
    std::vector<int> new_blocks;
  };
  Changes take_changes();

  // Whether b's coordinates fit the shorts of a hash entry (inline: allocation asks it for
  // every block of every pixel's band).
  static bool block_in_range(const Eigen::Vector3i& b) {
    const int lo = std::numeric_limits<short>::min(), hi = std::numeric_limits<short>::max();
    return b.x() >= lo && b.x() <= hi && b.y() >= lo && b.y() <= hi && b.z() >= lo && b.z() <= hi;
  }

 private:
  int allocate_block();
  void set_entry(int slot, const Eigen::Vector3i& b, int ptr);

  MapConfig config_;
  kf_map_params params_{};
  std::vector<kf_hash_entry> entries_;
  std::unique_ptr<kf_voxel[]> voxels_;  // a block's voxels are initialised when it is allocated
  std::unique_ptr<kf_voxel_rgb[]> colors_;
  int next_block_ = 0;
  int next_excess_ = 0;
  Changes changes_;
};

}  // namespace kf
