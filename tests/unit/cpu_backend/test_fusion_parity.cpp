// The fusion loops (backend/cpu/cpu_fusion.cpp: the lane form of each SIMD target and the
// scalar one) against the one-voxel-at-a-time loop of shared/tsdf_update.h: after fusing real
// frames, every voxel (and colour) has the same bits; the Combined kernel's selection keys are
// the same as the scalar target's.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "analytic_depth.hpp"
#include "fr1_frames.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/shared/combined.h"
#include "reference_loops.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

// Number of voxels (depth or colour) that differ between the two maps' blocks.
long differing_voxels(const TsdfMap& a, const TsdfMap& b) {
  long n = 0;
  EXPECT_EQ(a.allocated_blocks(), b.allocated_blocks());
  for (int slot : a.allocated_slots()) {
    const kf_hash_entry& e = a.entries()[slot];
    const int other = b.find_block({e.x, e.y, e.z});
    if (other < 0) return -1;
    for (int i = 0; i < KF_BLOCK_VOXELS; ++i) {
      n += std::memcmp(&a.block(e.ptr)[i], &b.block(other)[i], sizeof(kf_voxel)) != 0;
      if (a.colors() != nullptr)
        n += std::memcmp(&a.colors()[std::size_t(e.ptr) * KF_BLOCK_VOXELS + i],
                         &b.colors()[std::size_t(other) * KF_BLOCK_VOXELS + i],
                         sizeof(kf_voxel_rgb)) != 0;
    }
  }
  return n;
}

// Voxels with a weight: the comparison means something.
long observed_voxels(const TsdfMap& map) {
  long n = 0;
  for (int slot : map.allocated_slots())
    for (int i = 0; i < KF_BLOCK_VOXELS; ++i) n += map.block(map.entries()[slot].ptr)[i].w > 0;
  return n;
}

void fuse_both(CpuMapBackend& fast, CpuMapBackend& reference, const MapFrame& frame) {
  fast.allocate(frame);
  reference.allocate(frame);
  fast.integrate(frame);
  test::reference_integrate(reference.map(), reference.allocator().visible_slots(), frame);
}

// The settings of the fr1 comparison: colour on, a weight cap reached within the frames.
MapConfig fr1_config() {
  MapConfig config;
  config.with_color = true;
  config.max_weight = 6;
  return config;
}

MapFrame fr1_frame(const test::Fr1Frames& f, std::size_t i, bool with_color) {
  return {&f.depth[i], with_color ? &f.color[i] : nullptr, f.K, f.T_W_C[i]};
}

// The reference loop's map after the fr1 frames (every other one depth only), built once for
// every target's comparison.
const CpuMapBackend& fr1_reference() {
  static const std::unique_ptr<CpuMapBackend> reference = [] {
    const test::Fr1Frames& f = test::fr1_frames();
    auto r = std::make_unique<CpuMapBackend>(fr1_config());
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      const MapFrame frame = fr1_frame(f, i, i % 2 == 0);
      r->allocate(frame);
      test::reference_integrate(r->map(), r->allocator().visible_slots(), frame);
    }
    return r;
  }();
  return *reference;
}

// Every target the machine runs, the scalar one included (its loop is cpu_fusion.cpp's own,
// not the test's reference).
std::vector<SimdTarget> all_targets() {
  return supported_simd_targets();
}

class FusionParity : public ::testing::TestWithParam<SimdTarget> {};

TEST_P(FusionParity, Fr1DepthAndColourMatchTheScalarLoop) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  const CpuMapBackend& reference = fr1_reference();
  test::ScopedSimdTarget target(GetParam());
  CpuMapBackend fast(fr1_config());
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    const MapFrame frame = fr1_frame(f, i, i % 2 == 0);  // depth-only frames too
    fast.allocate(frame);
    fast.integrate(frame);
  }
  EXPECT_GT(observed_voxels(reference.map()), 500000);
  EXPECT_EQ(differing_voxels(fast.map(), reference.map()), 0);
}

// The Combined kernel's fusion (cpu_integrate_blocks_with_keys): the voxels and every pixel's
// selection key as the scalar target leaves them.
class FusionKeysParity : public ::testing::TestWithParam<SimdTarget> {};

TEST_P(FusionKeysParity, Fr1CombinedKeysMatchTheScalarTarget) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  CpuMapBackend fast(fr1_config()), scalar(fr1_config());
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> thread_keys;
  std::vector<std::uint64_t> fast_keys, scalar_keys;
  long keyed = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const MapFrame frame = fr1_frame(f, i, i % 2 == 0);
    fast.allocate(frame);
    scalar.allocate(frame);
    {
      test::ScopedSimdTarget target(SimdTarget::kScalar);
      cpu_integrate_blocks_with_keys(scalar.map(), scalar.allocator().visible_slots(), frame,
                                     thread_keys, scalar_keys);
    }
    {
      test::ScopedSimdTarget target(GetParam());
      cpu_integrate_blocks_with_keys(fast.map(), fast.allocator().visible_slots(), frame,
                                     thread_keys, fast_keys);
    }
    ASSERT_EQ(fast_keys.size(), scalar_keys.size());
    long differing = 0;
    for (std::size_t p = 0; p < fast_keys.size(); ++p) {
      differing += fast_keys[p] != scalar_keys[p];
      keyed += scalar_keys[p] != KF_COMBINED_NO_KEY;
    }
    EXPECT_EQ(differing, 0) << "frame " << i;
  }
  EXPECT_GT(keyed, 6 * 20000);  // measured 184620: a key for 40% of the 320x240 pixels
  EXPECT_EQ(differing_voxels(fast.map(), scalar.map()), 0);
}

// Blocks on both sides of the origin and voxels behind the camera, in front of it and
// outside the image.
TEST_P(FusionParity, SyntheticSceneAroundTheOrigin) {
  test::SphereAndWall scene;
  scene.centre_W = Eigen::Vector3d(0.02, -0.03, 0.0);
  scene.wall_z_W = 0.5;
  const PinholeIntrinsics K = test::test_intrinsics();
  MapConfig config;
  config.num_buckets = 0x10000;
  config.excess_size = 0x4000;
  config.num_blocks = 0x4000;
  test::ScopedSimdTarget target(GetParam());
  CpuMapBackend fast(config), reference(config);
  for (int i = 0; i < 4; ++i) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(0.04 * i - 0.06, 0.01 * i, -0.8);
    T.linear() = Eigen::AngleAxisd(0.15 * (i - 1.5), Eigen::Vector3d::UnitY()).toRotationMatrix();
    const DepthImage depth = scene.render(K, T);
    fuse_both(fast, reference, {&depth, nullptr, K, T});
  }
  EXPECT_GT(observed_voxels(reference.map()), 50000);
  EXPECT_EQ(differing_voxels(fast.map(), reference.map()), 0);
}

INSTANTIATE_TEST_SUITE_P(Targets, FusionParity, ::testing::ValuesIn(all_targets()),
                         test::SimdTargetParamName);
INSTANTIATE_TEST_SUITE_P(Targets, FusionKeysParity, ::testing::ValuesIn(test::lane_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
