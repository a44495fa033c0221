#include "knobfusion/map/tsdf_map.hpp"

#include <algorithm>
#include <limits>

#include "knobfusion/core/error.hpp"
#include "knobfusion/shared/tsdf_update.h"

namespace kf {

namespace {
kf_hash_entry empty_entry() {
  kf_hash_entry e{};
  e.offset = 0;
  e.ptr = KF_ENTRY_EMPTY;
  return e;
}
}  // namespace

TsdfMap::TsdfMap(const MapConfig& config) : config_(config) {
  config_.validate();
  params_.voxel_size_m = config_.voxel_size_m;
  params_.mu_m = config_.mu_m;
  params_.max_weight = config_.max_weight;
  params_.bucket_mask = static_cast<kf_uint>(config_.num_buckets - 1);
  params_.num_buckets = config_.num_buckets;
  params_.excess_size = config_.excess_size;
  entries_.assign(static_cast<std::size_t>(config_.num_buckets) + config_.excess_size,
                  empty_entry());
  // Left uninitialised on purpose: the pool is touched only as blocks are allocated, so a
  // large pool costs no time or resident memory until it is used.
  voxels_.reset(new kf_voxel[static_cast<std::size_t>(config_.num_blocks) * KF_BLOCK_VOXELS]);
  if (config_.with_color)
    colors_.reset(new kf_voxel_rgb[static_cast<std::size_t>(config_.num_blocks) * KF_BLOCK_VOXELS]);
}

int TsdfMap::find_slot(const Eigen::Vector3i& b) const {
  if (!block_in_range(b)) return -1;
  int slot = static_cast<int>(kf_hash_block(b.x(), b.y(), b.z(), params_.bucket_mask));
  while (true) {
    const kf_hash_entry& e = entries_[slot];
    if (kf_entry_is(e, b.x(), b.y(), b.z())) return slot;
    if (e.offset < 1) return -1;
    slot = params_.num_buckets + e.offset - 1;
  }
}

int TsdfMap::find_block(const Eigen::Vector3i& b) const {
  const int slot = find_slot(b);
  return slot < 0 ? -1 : entries_[slot].ptr;
}

int TsdfMap::allocate_block() {
  const int ptr = next_block_++;
  kf_voxel* v = block(ptr);
  std::fill(v, v + KF_BLOCK_VOXELS, kf_voxel_empty());
  if (colors_) {
    kf_voxel_rgb* c = colors_.get() + static_cast<std::size_t>(ptr) * KF_BLOCK_VOXELS;
    std::fill(c, c + KF_BLOCK_VOXELS, kf_voxel_rgb{});
  }
  changes_.new_blocks.push_back(ptr);
  return ptr;
}

void TsdfMap::set_entry(int slot, const Eigen::Vector3i& b, int ptr) {
  kf_hash_entry& e = entries_[slot];
  e.x = static_cast<short>(b.x());
  e.y = static_cast<short>(b.y());
  e.z = static_cast<short>(b.z());
  e.pad = 0;
  e.ptr = ptr;
  changes_.slots.push_back(slot);
}

InsertResult TsdfMap::find_or_insert(const Eigen::Vector3i& b, int* slot_out) {
  int slot = static_cast<int>(kf_hash_block(b.x(), b.y(), b.z(), params_.bucket_mask));
  if (entries_[slot].ptr == KF_ENTRY_EMPTY) {
    // Blocks are never freed one by one, so an empty bucket heads no chain.
    if (next_block_ >= config_.num_blocks) return InsertResult::kPoolFull;
    set_entry(slot, b, allocate_block());
    *slot_out = slot;
    return InsertResult::kAllocated;
  }
  while (true) {
    const kf_hash_entry& e = entries_[slot];
    if (kf_entry_is(e, b.x(), b.y(), b.z())) {
      *slot_out = slot;
      return InsertResult::kFound;
    }
    if (e.offset < 1) break;
    slot = params_.num_buckets + e.offset - 1;
  }
  if (next_excess_ >= config_.excess_size) return InsertResult::kExcessFull;
  if (next_block_ >= config_.num_blocks) return InsertResult::kPoolFull;
  const int excess = next_excess_++;
  const int new_slot = params_.num_buckets + excess;
  entries_[slot].offset = excess + 1;
  changes_.slots.push_back(slot);
  entries_[new_slot].offset = 0;
  set_entry(new_slot, b, allocate_block());
  *slot_out = new_slot;
  return InsertResult::kAllocated;
}

std::vector<int> TsdfMap::allocated_slots() const {
  std::vector<int> out;
  out.reserve(next_block_);
  for (int i = 0; i < entry_count(); ++i)
    if (entries_[i].ptr >= 0) out.push_back(i);
  return out;
}

void TsdfMap::reset() {
  std::fill(entries_.begin(), entries_.end(), empty_entry());
  next_block_ = 0;
  next_excess_ = 0;
  changes_ = {};
  changes_.reset = true;
}

void TsdfMap::copy_from(const TsdfMap& other) {
  const MapConfig& a = config_;
  const MapConfig& b = other.config_;
  if (a.num_buckets != b.num_buckets || a.excess_size != b.excess_size ||
      a.num_blocks != b.num_blocks || a.with_color != b.with_color ||
      a.voxel_size_m != b.voxel_size_m || a.mu_m != b.mu_m || a.max_weight != b.max_weight)
    throw Error("TsdfMap::copy_from: the maps have different configurations");
  entries_ = other.entries_;
  next_block_ = other.next_block_;
  next_excess_ = other.next_excess_;
  const std::size_t n = static_cast<std::size_t>(next_block_) * KF_BLOCK_VOXELS;
  std::copy(other.voxels_.get(), other.voxels_.get() + n, voxels_.get());
  if (colors_) std::copy(other.colors_.get(), other.colors_.get() + n, colors_.get());
  changes_ = {};
  changes_.reset = true;
}

void TsdfMap::restore(std::vector<kf_hash_entry> entries, const kf_voxel* voxels,
                      const kf_voxel_rgb* colors, int blocks, int used_excess) {
  if (entries.size() != entries_.size() || blocks < 0 || blocks > config_.num_blocks ||
      used_excess < 0 || used_excess > config_.excess_size || (colors_ && !colors && blocks > 0))
    throw Error("TsdfMap::restore: the saved map does not fit this map's configuration");
  entries_ = std::move(entries);
  next_block_ = blocks;
  next_excess_ = used_excess;
  const std::size_t n = static_cast<std::size_t>(blocks) * KF_BLOCK_VOXELS;
  std::copy(voxels, voxels + n, voxels_.get());
  if (colors_) std::copy(colors, colors + n, colors_.get());
  changes_ = {};
  changes_.reset = true;
}

TsdfMap::Changes TsdfMap::take_changes() {
  Changes out = std::move(changes_);
  changes_ = {};
  return out;
}

}  // namespace kf
