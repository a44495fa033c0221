#pragma once
// A compact mirror of a TsdfMap's hash table for the CPU's block lookups. The map's table is
// sized for a whole room (~650k entries, 10 MB), so nearly every lookup of a ray march misses
// the caches; this one holds the same blocks in a table sized to the blocks actually allocated
// (8 buckets per block: 1 MB for fr1/xyz's 8400 blocks). It is a kf_hash_entry table of its
// own (same hash, same chain layout), so shared/hashing.h's kf_find_block reads it unchanged
// and returns the same pool index as on the map's table.
//
// Beside it, while the allocated blocks fit a box of at most kMaxGridCells blocks, the same
// answers as a dense grid over that box (BlockGrid): one 4-byte read per lookup where the hash
// needs two 16-byte entries compared, which is what the vector ray march's lookups cost
// (fr1/xyz: 0.6 MB).
#include <vector>

#include "knobfusion/map/tsdf_map.hpp"

namespace kf {

// Pool indices of the blocks in a box, -1 where none is allocated, x fastest. Every allocated
// block lies inside the box, so a block outside it is not allocated.
struct BlockGrid {
  const int* cells = nullptr;  // null: no grid (the box would exceed kMaxGridCells)
  int origin[3] = {0, 0, 0};   // block coordinates of cell 0
  int size[3] = {0, 0, 0};     // cells per axis
  int stride_y = 0, stride_z = 0;

  // The cell of block (bx, by, bz), or -1 outside the box.
  long cell_of(int bx, int by, int bz) const {
    const unsigned rx = static_cast<unsigned>(bx - origin[0]);
    const unsigned ry = static_cast<unsigned>(by - origin[1]);
    const unsigned rz = static_cast<unsigned>(bz - origin[2]);
    if (rx >= static_cast<unsigned>(size[0]) || ry >= static_cast<unsigned>(size[1]) ||
        rz >= static_cast<unsigned>(size[2]))
      return -1;
    return rx + static_cast<long>(ry) * stride_y + static_cast<long>(rz) * stride_z;
  }
  // = kf_find_block on the index's table (cells must not be null).
  int find(int bx, int by, int bz) const {
    const long cell = cell_of(bx, by, bz);
    return cell < 0 ? -1 : cells[cell];
  }
};

class CpuBlockIndex {
 public:
  // Brings the index up to date with `map`, always the same map. It follows the map's change
  // log (TsdfMap::take_changes), which it consumes: the CPU backend has no other mirror to feed.
  // Should someone else take the log, the block count disagrees and the index is rebuilt.
  void sync(TsdfMap& map);
  // Builds the index of `map` from scratch.
  void rebuild(const TsdfMap& map);

  const kf_hash_entry* entries() const { return entries_.data(); }
  // The map's parameters with this table's bucket count and excess size.
  kf_map_params params() const { return params_; }
  int blocks() const { return blocks_; }
  // The dense grid of the same blocks (cells null when the box is too large).
  const BlockGrid& grid() const { return grid_; }

  // The largest grid kept (16 MB); beyond it lookups use the hash table alone.
  static constexpr long kMaxGridCells = 1L << 22;
  // Cells of margin around the allocated blocks' box when the grid is built, so that a map
  // growing by a few blocks a frame rebuilds it rarely.
  static constexpr int kGridMargin = 4;

 private:
  void insert(const kf_hash_entry& e);
  void rebuild_grid(const TsdfMap& map);

  std::vector<kf_hash_entry> entries_;
  kf_map_params params_{};
  int blocks_ = 0;  // blocks held
  int next_excess_ = 0;
  std::vector<int> grid_cells_;
  BlockGrid grid_;
  bool grid_stale_ = false;  // a block was inserted outside the grid's box
};

}  // namespace kf
