// BlockAllocator against its algorithm as first written (sequential, K.backproject and the
// scalar band_segment per pixel): the same blocks allocated, in the same pool order, and the
// same visible set, frame after frame, on every SIMD target.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "fr1_frames.hpp"
#include "knobfusion/map/band_segments.hpp"
#include "knobfusion/map/block_allocator.hpp"
#include "knobfusion/map/block_traversal.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

// The first allocator: every pixel's band [d - mu, d + mu] through the block grid, missing
// blocks allocated in sorted order, then last frame's visible blocks still in view.
struct ReferenceAllocator {
  std::set<int> visible;

  void allocate(TsdfMap& map, const DepthImage& depth, const PinholeIntrinsics& K,
                const Pose& T_W_C) {
    BandGeometry g;
    const Eigen::Matrix3f R_W_C = T_W_C.linear().cast<float>();
    const Eigen::Vector3f t_W_C = T_W_C.translation().cast<float>();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) g.R_W_C[3 * i + j] = R_W_C(i, j);
      g.t_W_C[i] = t_W_C[i];
    }
    g.mu_m = map.config().mu_m;
    g.inv_block_m = 1.0f / (map.config().voxel_size_m * KF_BLOCK_SIZE);
    std::set<int> now;
    std::set<std::tuple<int, int, int>> missing;
    for (int y = 0; y < depth.height(); ++y)
      for (int x = 0; x < depth.width(); ++x) {
        const float d = depth.at(x, y);
        if (!(d > 0.f)) continue;
        const Eigen::Vector3f p_C = K.backproject(static_cast<float>(x), static_cast<float>(y), d);
        Eigen::Vector3f a, b;
        band_segment(g, p_C.data(), a.data(), b.data());
        for_each_block_on_segment(a, b, [&](const Eigen::Vector3i& block) {
          if (!TsdfMap::block_in_range(block)) return;
          const int slot = map.find_slot(block);
          if (slot >= 0)
            now.insert(slot);
          else
            missing.insert({block.x(), block.y(), block.z()});
        });
      }
    // The allocator sorts its packed keys (x | y << 16 | z << 32): z, then y, then x, as
    // unsigned 16-bit values.
    std::vector<Eigen::Vector3i> order;
    for (const auto& [bx, by, bz] : missing) order.emplace_back(bx, by, bz);
    auto key = [](const Eigen::Vector3i& b) {
      auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(v)); };
      return u(b.x()) | (u(b.y()) << 16) | (u(b.z()) << 32);
    };
    std::sort(order.begin(), order.end(),
              [&](const Eigen::Vector3i& l, const Eigen::Vector3i& r) { return key(l) < key(r); });
    for (const Eigen::Vector3i& block : order) {
      int slot;
      const InsertResult result = map.find_or_insert(block, &slot);
      if (result == InsertResult::kAllocated || result == InsertResult::kFound) now.insert(slot);
    }
    const Pose T_C_W = T_W_C.inverse();
    const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
    const Eigen::Vector3f t = T_C_W.translation().cast<float>();
    for (int slot : visible) {
      const kf_hash_entry& e = map.entries()[slot];
      if (now.count(slot) == 0 &&
          block_in_view({e.x, e.y, e.z}, map.config().voxel_size_m, K, R, t))
        now.insert(slot);
    }
    visible = now;
  }
};

class AllocationParity : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(AllocationParity, Fr1BlocksAndVisibleSetsMatchTheFirstAllocator) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  MapConfig config;
  config.num_buckets = 0x10000;  // small tables: collisions and excess chains
  config.excess_size = 0x8000;
  TsdfMap fast_map(config), reference_map(config);
  BlockAllocator fast(fast_map);
  ReferenceAllocator reference;
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    fast.allocate(fast_map, f.depth[i], f.K, f.T_W_C[i]);
    reference.allocate(reference_map, f.depth[i], f.K, f.T_W_C[i]);
    ASSERT_EQ(fast_map.allocated_blocks(), reference_map.allocated_blocks()) << "frame " << i;
    const std::set<int> visible(fast.visible_slots().begin(), fast.visible_slots().end());
    EXPECT_EQ(visible.size(), fast.visible_slots().size()) << "listed once";
    EXPECT_EQ(visible, reference.visible) << "frame " << i;
  }
  EXPECT_GT(fast_map.allocated_blocks(), 1000);
  EXPECT_GT(fast_map.used_excess_entries(), 0);
  // Same blocks in the same pool order: every slot holds the same block and pool index.
  for (int slot = 0; slot < fast_map.entry_count(); ++slot) {
    const kf_hash_entry &a = fast_map.entries()[slot], &b = reference_map.entries()[slot];
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.ptr == b.ptr && a.offset == b.offset)
        << "slot " << slot;
  }
}

// Every target, the scalar one included (the band segments are lane code too).
INSTANTIATE_TEST_SUITE_P(Simd, AllocationParity, ::testing::ValuesIn(supported_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
