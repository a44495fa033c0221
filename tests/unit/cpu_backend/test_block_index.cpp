// CpuBlockIndex: the compact table must answer every lookup as the map's own table does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "knobfusion/backend/cpu/cpu_block_index.hpp"

namespace kf {
namespace {

MapConfig small_config() {
  MapConfig c;
  c.num_buckets = 0x4000;
  c.excess_size = 0x4000;
  c.num_blocks = 0x4000;
  return c;
}

// Every allocated block and a band of unallocated neighbours read the same from both tables
// (and from the index's grid, where it has one).
void expect_same_lookups(const TsdfMap& map, const CpuBlockIndex& index) {
  ASSERT_EQ(index.blocks(), map.allocated_blocks());
  const BlockGrid& grid = index.grid();
  int allocated = 0;
  for (int slot : map.allocated_slots()) {
    const kf_hash_entry& e = map.entries()[slot];
    for (int dx = -1; dx <= 1; ++dx) {
      const Eigen::Vector3i b(e.x + dx, e.y, e.z - dx);
      const int expected = map.find_block(b);
      ASSERT_EQ(kf_find_block(index.entries(), index.params(), b.x(), b.y(), b.z()), expected)
          << b.transpose();
      if (grid.cells != nullptr) {
        ASSERT_EQ(grid.find(b.x(), b.y(), b.z()), expected) << b.transpose();
      }
    }
    ++allocated;
  }
  EXPECT_EQ(allocated, map.allocated_blocks());
}

// Blocks on the grid's faces and just outside them: allocated ones found, the rest -1.
void expect_grid_edges(const TsdfMap& map, const CpuBlockIndex& index) {
  const BlockGrid& g = index.grid();
  ASSERT_NE(g.cells, nullptr);
  for (int a = 0; a < 3; ++a)
    for (int at : {g.origin[a] - 1, g.origin[a], g.origin[a] + g.size[a] - 1,
                   g.origin[a] + g.size[a], -32768, 32767})
      for (int other = -3; other <= 3; ++other) {
        Eigen::Vector3i b(other, -other, 2 * other);
        b[a] = at;
        ASSERT_EQ(g.find(b.x(), b.y(), b.z()), map.find_block(b)) << b.transpose();
      }
}

std::vector<Eigen::Vector3i> random_blocks(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> coord(-60, 60);
  std::vector<Eigen::Vector3i> out;
  for (int i = 0; i < n; ++i) out.emplace_back(coord(rng), coord(rng), coord(rng));
  return out;
}

void insert_all(TsdfMap& map, const std::vector<Eigen::Vector3i>& blocks) {
  int slot;
  for (const auto& b : blocks) ASSERT_NE(map.find_or_insert(b, &slot), InsertResult::kPoolFull);
}

TEST(CpuBlockIndex, FollowsIncrementalAllocationAndGrowth) {
  TsdfMap map(small_config());
  CpuBlockIndex index;
  const auto blocks = random_blocks(3000, 1);
  // Small batches first (incremental inserts), then past a quarter of the 4096 minimum buckets
  // (rebuilds at a larger size).
  for (std::size_t done = 0; done < blocks.size();) {
    const std::size_t n = std::min<std::size_t>(done < 200 ? 7 : 400, blocks.size() - done);
    insert_all(map, {blocks.begin() + done, blocks.begin() + done + n});
    done += n;
    index.sync(map);
    expect_same_lookups(map, index);
  }
}

TEST(CpuBlockIndex, GridGrowsWithTheMapAndAnswersAtItsEdges) {
  TsdfMap map(small_config());
  CpuBlockIndex index;
  insert_all(map, {Eigen::Vector3i(0, 0, 0)});
  index.sync(map);
  expect_same_lookups(map, index);
  expect_grid_edges(map, index);
  // Each new block further out than the margin: the grid must move its box to hold it.
  for (int step = 1; step <= 6; ++step) {
    const int far = step * (CpuBlockIndex::kGridMargin + 3);
    insert_all(map, {Eigen::Vector3i(far, -far, far / 2), Eigen::Vector3i(-far, far / 3, -far)});
    index.sync(map);
    expect_same_lookups(map, index);
    expect_grid_edges(map, index);
    EXPECT_EQ(index.grid().find(far, -far, far / 2), map.find_block({far, -far, far / 2}));
    EXPECT_GE(index.grid().find(far, -far, far / 2), 0);
  }
}

TEST(CpuBlockIndex, NoGridWhenTheBlocksSpanTooLargeABox) {
  TsdfMap map(small_config());
  CpuBlockIndex index;
  insert_all(map, {Eigen::Vector3i(-20000, 0, 0), Eigen::Vector3i(20000, 0, 0),
                   Eigen::Vector3i(0, 20000, 0)});
  index.sync(map);
  EXPECT_EQ(index.grid().cells, nullptr);
  expect_same_lookups(map, index);  // the hash table still answers
  // Back to a small map after a reset: the grid returns.
  map.reset();
  insert_all(map, random_blocks(100, 5));
  index.sync(map);
  ASSERT_NE(index.grid().cells, nullptr);
  expect_same_lookups(map, index);
  expect_grid_edges(map, index);
}

TEST(CpuBlockIndex, ChainsOfCollidingBlocks) {
  TsdfMap map(small_config());
  // Blocks that share a bucket of the index's smallest table (4096 buckets).
  std::vector<Eigen::Vector3i> same_bucket;
  const kf_uint target = kf_hash_block(3, -2, 5, 4095);
  for (int x = -100; x <= 100 && same_bucket.size() < 6; ++x)
    for (int y = -100; y <= 100 && same_bucket.size() < 6; ++y)
      if (kf_hash_block(x, y, 5, 4095) == target) same_bucket.emplace_back(x, y, 5);
  ASSERT_EQ(same_bucket.size(), 6u);
  CpuBlockIndex index;
  for (const auto& b : same_bucket) {
    insert_all(map, {b});
    index.sync(map);
    expect_same_lookups(map, index);
  }
}

TEST(CpuBlockIndex, RebuildsAfterResetOrWhenTheChangeLogWasTakenElsewhere) {
  TsdfMap map(small_config());
  CpuBlockIndex index;
  insert_all(map, random_blocks(300, 2));
  index.sync(map);
  map.reset();
  insert_all(map, random_blocks(100, 3));
  index.sync(map);
  expect_same_lookups(map, index);
  insert_all(map, random_blocks(50, 4));
  map.take_changes();  // a consumer other than the index
  index.sync(map);
  expect_same_lookups(map, index);
}

// The inline min / max of shared/platform.h return what glibc's fminf / fmaxf return, for the
// special cases too (called through pointers, so that the compiler cannot fold them).
TEST(SharedPlatform, InlineMinMaxMatchLibm) {
  float (*volatile libm_min)(float, float) = fminf;
  float (*volatile libm_max)(float, float) = fmaxf;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float values[] = {0.0f,  -0.0f,   1.0f, -1.0f,
                          1e30f, -1e-30f, nan,  std::numeric_limits<float>::infinity()};
  for (float a : values)
    for (float b : values) {
      const float lo = kf_host_fmin(a, b), hi = kf_host_fmax(a, b);
      const float lo_ref = libm_min(a, b), hi_ref = libm_max(a, b);
      EXPECT_EQ(std::memcmp(&lo, &lo_ref, 4), 0) << a << " " << b;
      EXPECT_EQ(std::memcmp(&hi, &hi_ref, 4), 0) << a << " " << b;
    }
}

}  // namespace
}  // namespace kf
