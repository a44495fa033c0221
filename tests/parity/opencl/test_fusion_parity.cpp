// Depth Fusion on the OpenCL device against the CPU backend, for a stratified sample of the
// valid knob sets: every voxel equal within one fixed-point unit, weights exactly.
#include <gtest/gtest.h>

#include "parity_fixture.hpp"

namespace kf {
namespace {

class FusionParity : public ::testing::TestWithParam<KnobSet> {};

TEST_P(FusionParity, VoxelsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  for (const test::ParityScene* scene : test::parity_scenes()) {
    const test::FusionComparison c = test::fuse_on_both(GetParam(), *scene);
    EXPECT_TRUE(c.diff.same_blocks) << scene->name;
    EXPECT_LE(c.diff.max_sdf, 1) << scene->name << ": " << c.diff.voxels_differing
                                 << " voxels differ";
    EXPECT_EQ(c.diff.max_weight, 0) << scene->name;
    EXPECT_GT(c.cpu_blocks, 100) << scene->name;
  }
}

// VoxelVector rewrites the voxel loop with OpenCL vector types; each lane does the scalar
// operations in order, so these forms must leave the very voxels the CPU backend leaves.
class FusionVectorParity : public ::testing::TestWithParam<KnobSet> {};

TEST_P(FusionVectorParity, VoxelsEqualTheCpuBackendExactly) {
  KF_REQUIRE_OPENCL();
  for (const test::ParityScene* scene : test::parity_scenes()) {
    const test::FusionComparison c = test::fuse_on_both(GetParam(), *scene);
    EXPECT_TRUE(c.diff.same_blocks) << scene->name;
    EXPECT_EQ(c.diff.max_sdf, 0) << scene->name << ": " << c.diff.voxels_differing
                                 << " voxels differ";
    EXPECT_EQ(c.diff.max_weight, 0) << scene->name;
    EXPECT_GT(c.cpu_blocks, 100) << scene->name;
  }
}

// Colour fusion (kf_color_update per updated voxel near the surface) in the scalar loop and in
// the vector loop's per-lane extras: the CPU backend's colours exactly.
TEST(FusionColourParity, ScalarAndVectorFormsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  for (const KnobSet& knobs : test::parsed_knob_sets(
           KernelKind::kFusion, {"", "xyz_loop=loop,entryid_loop=wi,voxel_vector=16"}))
    for (const test::ParityScene* scene : test::parity_scenes()) {
      const test::FusionComparison c = test::fuse_on_both(knobs, *scene, true);
      const std::string where = scene->name + " " + knobs.to_string();
      ASSERT_TRUE(c.diff.same_blocks) << where;
      EXPECT_LE(c.diff.max_sdf, 1) << where;
      EXPECT_GT(c.coloured_voxels, 1000) << where;
      EXPECT_EQ(c.colours_differing, 0) << where << " of " << c.coloured_voxels;
    }
}

std::string knob_name(const ::testing::TestParamInfo<KnobSet>& info) {
  return info.param.hash_hex();
}

INSTANTIATE_TEST_SUITE_P(
    Sample, FusionParity,
    ::testing::ValuesIn(test::runnable_stratified_knob_sets(KernelKind::kFusion, 50, 1)),
    knob_name);

INSTANTIATE_TEST_SUITE_P(Forms, FusionVectorParity,
                         ::testing::ValuesIn(test::parsed_knob_sets(
                             KernelKind::kFusion,
                             {"xyz_loop=loop,entryid_loop=wi,entryid_num_wi=64,voxel_vector=16",
                              "xyz_loop=loop,entryid_loop=wg,voxel_vector=8",
                              "xyz_loop=loop,entryid_loop=loop,voxel_vector=16,xyz_unroll=4"})),
                         knob_name);

}  // namespace
}  // namespace kf
