#include "knobfusion/map/block_allocator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "knobfusion/map/band_segments.hpp"
#include "knobfusion/map/block_traversal.hpp"

namespace kf {

namespace {

std::uint64_t pack_block(const Eigen::Vector3i& b) {
  auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(v)); };
  return u(b.x()) | (u(b.y()) << 16) | (u(b.z()) << 32) | (1ull << 48);
}
Eigen::Vector3i unpack_block(std::uint64_t k) {
  auto s = [](std::uint64_t v) { return static_cast<int>(static_cast<std::int16_t>(v & 0xffff)); };
  return {s(k), s(k >> 16), s(k >> 32)};
}

// Per-thread state of the parallel pass: a direct-mapped cache of recently seen blocks (the
// ~200 pixels that fall into one block at 1.5 m would otherwise look it up ~200 times), the
// slots found and the blocks missing from the map.
struct ThreadScratch {
  static constexpr std::size_t kCacheSize = 4096;
  std::vector<std::uint64_t> recent = std::vector<std::uint64_t>(kCacheSize, 0);
  std::vector<int> found_slots;
  std::vector<std::uint64_t> missing;
  BandRow band;
};

}  // namespace

BlockAllocator::BlockAllocator(const TsdfMap& map)
    : visible_stamp_(static_cast<std::size_t>(map.entry_count()), 0) {}

void BlockAllocator::reset() {
  std::fill(visible_stamp_.begin(), visible_stamp_.end(), 0);
  frame_ = 0;
  visible_slots_.clear();
}

void BlockAllocator::restore_visible(std::vector<int> slots) {
  reset();
  begin_frame();
  for (int slot : slots) visible_stamp_[static_cast<std::size_t>(slot)] = frame_;
  visible_slots_ = std::move(slots);
}

void BlockAllocator::begin_frame() {
  if (++frame_ == 0) {  // wrapped after 2^32 frames: clear the stamps once
    std::fill(visible_stamp_.begin(), visible_stamp_.end(), 0);
    frame_ = 1;
  }
}

bool BlockAllocator::mark_visible(int slot) {
  std::atomic_ref<std::uint32_t> stamp(visible_stamp_[static_cast<std::size_t>(slot)]);
  return stamp.exchange(frame_, std::memory_order_relaxed) != frame_;
}

bool block_in_view(const Eigen::Vector3i& b, float voxel_size_m, const PinholeIntrinsics& K,
                   const Eigen::Matrix3f& R_C_W, const Eigen::Vector3f& t_C_W) {
  const float block_m = voxel_size_m * KF_BLOCK_SIZE;
  const Eigen::Vector3f origin_W = b.cast<float>() * block_m;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f corner_W =
        origin_W + block_m * Eigen::Vector3f(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const Eigen::Vector3f p_C = R_C_W * corner_W + t_C_W;
    if (p_C.z() <= 1e-6f) continue;
    const Eigen::Vector2f uv = K.project(p_C);
    if (uv.x() >= 0 && uv.x() < K.width && uv.y() >= 0 && uv.y() < K.height) return true;
  }
  return false;
}

void BlockAllocator::add_still_visible(const TsdfMap& map, const std::vector<int>& previous,
                                       const PinholeIntrinsics& K, const Pose& T_W_C) {
  const Pose T_C_W = T_W_C.inverse();
  const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
  const Eigen::Vector3f t = T_C_W.translation().cast<float>();
  const float voxel = map.config().voxel_size_m;
  // The projections in parallel, the list appended in order (deterministic).
  std::vector<std::uint8_t> in_view(previous.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, previous.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i < range.end(); ++i) {
                        const int slot = previous[i];
                        const kf_hash_entry& e = map.entries()[slot];
                        if (e.ptr < 0 || visible_stamp_[slot] == frame_) continue;
                        in_view[i] = block_in_view({e.x, e.y, e.z}, voxel, K, R, t);
                      }
                    });
  for (std::size_t i = 0; i < previous.size(); ++i) {
    if (!in_view[i]) continue;
    visible_stamp_[previous[i]] = frame_;
    visible_slots_.push_back(previous[i]);
  }
}

AllocationStats BlockAllocator::allocate(TsdfMap& map, const DepthImage& depth_m,
                                         const PinholeIntrinsics& K, const Pose& T_W_C) {
  begin_frame();
  std::vector<int> previous;
  previous.swap(visible_slots_);

  BandGeometry geometry;
  const Eigen::Matrix3f R_W_C = T_W_C.linear().cast<float>();
  const Eigen::Vector3f t_W_C = T_W_C.translation().cast<float>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) geometry.R_W_C[3 * i + j] = R_W_C(i, j);
    geometry.t_W_C[i] = t_W_C[i];
  }
  geometry.mu_m = map.config().mu_m;
  geometry.inv_block_m = 1.0f / (map.config().voxel_size_m * KF_BLOCK_SIZE);

  // K.backproject's divisions, once per column and row: p_C = (rx d, ry d, d), the same bits.
  std::vector<float> ray_x(static_cast<std::size_t>(depth_m.width()));
  for (int x = 0; x < depth_m.width(); ++x) ray_x[x] = (static_cast<float>(x) - K.cx) / K.fx;

  // Pass 1 (parallel, read-only map): find the blocks each pixel's band touches.
  tbb::enumerable_thread_specific<ThreadScratch> scratch;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, depth_m.height(), 8), [&](const tbb::blocked_range<int>& rows) {
        ThreadScratch& local = scratch.local();
        const auto visit = [&](const Eigen::Vector3i& block) {
          if (!TsdfMap::block_in_range(block)) return;
          const std::uint64_t key = pack_block(block);
          std::uint64_t& cached = local.recent[kf_hash_block(block.x(), block.y(), block.z(),
                                                             ThreadScratch::kCacheSize - 1)];
          if (cached == key) return;
          cached = key;
          const int slot = map.find_slot(block);
          if (slot >= 0) {
            if (mark_visible(slot)) local.found_slots.push_back(slot);
          } else {
            local.missing.push_back(key);
          }
        };
        BandRow& band = local.band;
        for (int y = rows.begin(); y < rows.end(); ++y) {
          const float ray_y = (static_cast<float>(y) - K.cy) / K.fy;
          band_segments_row(geometry, ray_x.data(), ray_y,
                            depth_m.data() + static_cast<std::size_t>(y) * depth_m.width(),
                            depth_m.width(), band);
          // Neighbouring pixels' bands mostly lie in one and the same block: visited once.
          Eigen::Vector3i last_single(0x7fffffff, 0x7fffffff, 0x7fffffff);
          for (int k = 0; k < band.count; ++k) {
            if (band.single[k] != 0) {
              const Eigen::Vector3i cell(band.cell[0][k], band.cell[1][k], band.cell[2][k]);
              if (cell == last_single) continue;
              last_single = cell;
              visit(cell);
            } else {
              for_each_block_on_segment(Eigen::Vector3f(band.a[0][k], band.a[1][k], band.a[2][k]),
                                        Eigen::Vector3f(band.b[0][k], band.b[1][k], band.b[2][k]),
                                        visit);
            }
          }
        }
      });

  AllocationStats stats;
  std::vector<std::uint64_t> missing;
  for (ThreadScratch& local : scratch) {
    visible_slots_.insert(visible_slots_.end(), local.found_slots.begin(), local.found_slots.end());
    missing.insert(missing.end(), local.missing.begin(), local.missing.end());
  }
  stats.candidate_blocks = static_cast<std::int64_t>(visible_slots_.size());

  // Pass 2 (sequential): allocate the missing blocks, each once.
  std::sort(missing.begin(), missing.end());
  missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
  stats.candidate_blocks += static_cast<std::int64_t>(missing.size());
  for (std::uint64_t key : missing) {
    int slot = -1;
    switch (map.find_or_insert(unpack_block(key), &slot)) {
      case InsertResult::kAllocated:
        ++stats.new_blocks;
        break;
      case InsertResult::kFound:
        break;
      case InsertResult::kPoolFull:
        ++stats.dropped_pool_full;
        continue;
      case InsertResult::kExcessFull:
        ++stats.dropped_excess_full;
        continue;
    }
    if (mark_visible(slot)) visible_slots_.push_back(slot);
  }
  stats.dropped_blocks = stats.dropped_pool_full + stats.dropped_excess_full;

  // Pass 3: blocks seen last frame that are still in view stay visible (InfiniTAM keeps them so
  // that ray casting sees the model where the current depth has holes).
  add_still_visible(map, previous, K, T_W_C);
  stats.visible_blocks = static_cast<std::int64_t>(visible_slots_.size());
  return stats;
}

void BlockAllocator::find_visible(const TsdfMap& map, const PinholeIntrinsics& K,
                                  const Pose& T_W_C) {
  begin_frame();
  visible_slots_.clear();
  add_still_visible(map, map.allocated_slots(), K, T_W_C);
}

}  // namespace kf
