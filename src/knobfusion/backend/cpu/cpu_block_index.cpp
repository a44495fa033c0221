#include "knobfusion/backend/cpu/cpu_block_index.hpp"

#include <algorithm>

namespace kf {

namespace {
// Buckets per block at a rebuild; the table is rebuilt twice as large once blocks exceed a
// quarter of the buckets, so the load factor stays between 1/8 and 1/4.
constexpr int kBucketsPerBlock = 8;
constexpr int kMinBuckets = 4096;

kf_hash_entry empty_entry() {
  kf_hash_entry e{};
  e.ptr = KF_ENTRY_EMPTY;
  return e;
}
}  // namespace

void CpuBlockIndex::rebuild(const TsdfMap& map) {
  const int blocks = map.allocated_blocks();
  int buckets = kMinBuckets;
  while (buckets < kBucketsPerBlock * blocks) buckets *= 2;
  params_ = map.params();
  params_.num_buckets = buckets;
  params_.bucket_mask = static_cast<kf_uint>(buckets - 1);
  // At most buckets / 4 blocks are held before the next rebuild, so at most that many chain.
  params_.excess_size = buckets / 4 + 1;
  entries_.assign(static_cast<std::size_t>(buckets) + params_.excess_size, empty_entry());
  blocks_ = 0;
  next_excess_ = 0;
  grid_ = BlockGrid{};  // rebuilt below, after the table
  for (int slot : map.allocated_slots()) insert(map.entries()[slot]);
  rebuild_grid(map);
}

void CpuBlockIndex::rebuild_grid(const TsdfMap& map) {
  grid_stale_ = false;
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool any = false;
  for (int slot : map.allocated_slots()) {
    const kf_hash_entry& e = map.entries()[slot];
    const int c[3] = {e.x, e.y, e.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = any ? std::min(lo[a], c[a]) : c[a];
      hi[a] = any ? std::max(hi[a], c[a]) : c[a];
    }
    any = true;
  }
  long cells = 1;
  for (int a = 0; a < 3; ++a) {
    grid_.origin[a] = lo[a] - kGridMargin;
    grid_.size[a] = hi[a] - lo[a] + 1 + 2 * kGridMargin;
    cells *= grid_.size[a];
  }
  if (cells > kMaxGridCells) {
    grid_cells_.clear();
    grid_.cells = nullptr;
    return;
  }
  grid_.stride_y = grid_.size[0];
  grid_.stride_z = grid_.size[0] * grid_.size[1];
  grid_cells_.assign(static_cast<std::size_t>(cells), -1);
  grid_.cells = grid_cells_.data();
  for (int slot : map.allocated_slots()) {
    const kf_hash_entry& e = map.entries()[slot];
    grid_cells_[static_cast<std::size_t>(grid_.cell_of(e.x, e.y, e.z))] = e.ptr;
  }
}

void CpuBlockIndex::insert(const kf_hash_entry& e) {
  int slot = static_cast<int>(kf_hash_block(e.x, e.y, e.z, params_.bucket_mask));
  if (entries_[slot].ptr != KF_ENTRY_EMPTY) {
    while (true) {
      const kf_hash_entry& at = entries_[slot];
      if (kf_entry_is(at, e.x, e.y, e.z)) return;  // already held
      if (at.offset < 1) break;
      slot = params_.num_buckets + at.offset - 1;
    }
    const int excess = next_excess_++;
    entries_[slot].offset = excess + 1;
    slot = params_.num_buckets + excess;
  }
  kf_hash_entry& out = entries_[slot];
  out.x = e.x;
  out.y = e.y;
  out.z = e.z;
  out.pad = 0;
  out.offset = 0;
  out.ptr = e.ptr;
  ++blocks_;
  // No grid: its box was too large, and blocks are only added (anything else rebuilds), so it
  // stays too large. (During rebuild() the grid is built after the table.)
  if (grid_.cells == nullptr) return;
  const long cell = grid_.cell_of(e.x, e.y, e.z);
  if (cell >= 0)
    grid_cells_[static_cast<std::size_t>(cell)] = e.ptr;
  else
    grid_stale_ = true;
}

void CpuBlockIndex::sync(TsdfMap& map) {
  const TsdfMap::Changes changes = map.take_changes();
  const int blocks = map.allocated_blocks();
  if (entries_.empty() || changes.reset || 4 * blocks > params_.num_buckets) {
    rebuild(map);
    return;
  }
  for (int slot : changes.slots) {
    const kf_hash_entry& e = map.entries()[slot];
    if (e.ptr >= 0) insert(e);
  }
  // Someone else took the change log: the only safe answer is to start over.
  if (blocks_ != blocks) {
    rebuild(map);
    return;
  }
  if (grid_stale_) rebuild_grid(map);
}

}  // namespace kf
