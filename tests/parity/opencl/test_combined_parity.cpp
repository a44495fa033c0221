// The Combined kernel on the OpenCL device against the CPU backend's, for a stratified sample
// of the valid knob sets. Race-free designs (sdf_race = 0) must give the CPU's voxels and point
// map; racing designs (the paper's) the same voxels and points that differ on few pixels.
#include <gtest/gtest.h>

#include <cstring>

#include "knobfusion/backend/opencl/knobs/presets.hpp"
#include "parity_fixture.hpp"

namespace kf {
namespace {

struct CombinedOutputs {
  std::unique_ptr<MapBackend> backend;
  RaycastResult cast;
};

void fuse_and_project(MapBackend& backend, const test::ParityScene& scene, RaycastResult& out) {
  for (const test::ParityFrame& f : scene.frames) {
    const MapFrame frame{&f.depth, nullptr, scene.K, f.T_W_C};
    backend.allocate(frame);
    backend.integrate_and_cast(frame, out);
  }
}

// The footprint splat's two forms (a work-item per pixel, per row) give the same points to the
// bit, on every parity scene (the run above uses the form the device picks).
TEST(CombinedSplatForms, PixelAndRowKernelsAgreeBitForBit) {
  KF_REQUIRE_OPENCL();
  for (const test::ParityScene* scene : test::parity_scenes()) {
    RaycastResult cast[2];
    const SplatForm forms[2] = {SplatForm::kPixels, SplatForm::kRows};
    for (int i = 0; i < 2; ++i) {
      OpenClMapKnobs knobs;
      knobs.combined = knob_preset("cpu-fast").combined;
      knobs.splat_form = forms[i];
      OpenClMapBackend device(test::parity_map_config(), test::parity_device(), knobs,
                              scene->K.width, scene->K.height);
      fuse_and_project(device, *scene, cast[i]);
    }
    const Image<Float4>& a = cast[0].points_W;
    const Image<Float4>& b = cast[1].points_W;
    ASSERT_EQ(a.size(), b.size());
    long hits = 0;
    for (std::size_t i = 0; i < a.size(); ++i) hits += a[i].w > 0.f;
    EXPECT_GT(hits, 1000) << scene->name;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Float4)), 0) << scene->name;
  }
}

class CombinedParity : public ::testing::TestWithParam<KnobSet> {};

TEST_P(CombinedParity, MatchesTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  const bool races = GetParam().get("sdf_race") == 1;
  // Both post-passes (the footprint splat, the paper's one-pixel fill); the fill only for the
  // race-free designs, whose point maps must match to the bit.
  for (int splat_radius_px : {3, 0})
    for (const test::ParityScene* scene : test::parity_scenes()) {
      if (splat_radius_px == 0 && races) continue;
      MapConfig config = test::parity_map_config();
      config.combined_splat_radius_px = splat_radius_px;
      const std::string where = scene->name + " splat " + std::to_string(splat_radius_px);
      CpuMapBackend cpu(config);
      RaycastResult expected;
      fuse_and_project(cpu, *scene, expected);
      OpenClMapKnobs knobs;
      knobs.combined = GetParam();
      OpenClMapBackend device(config, test::parity_device(), knobs, scene->K.width,
                              scene->K.height);
      RaycastResult got;
      fuse_and_project(device, *scene, got);
      device.sync_to_host();

      const test::VoxelDiff v = test::compare_voxels(cpu.map(), device.map());
      EXPECT_TRUE(v.same_blocks) << where;
      EXPECT_LE(v.max_sdf, 1) << where;
      EXPECT_EQ(v.max_weight, 0) << where;
      const test::PointDiff p = test::compare_points(expected.points_W, got.points_W, 1e-5);
      EXPECT_GT(p.hits_a, 1000) << where;
      if (!races) {
        EXPECT_EQ(p.hit_mismatch, 0) << where;
        EXPECT_EQ(p.far_points, 0) << where << " max distance " << p.max_distance_m;
      } else {
        // A race keeps another candidate voxel of the same pixel: within the truncation band.
        EXPECT_LT(p.hit_mismatch + p.far_points, p.hits_a / 20) << where;
        EXPECT_LT(p.max_distance_m, 0.1) << where;
      }
    }
}

std::string knob_name(const ::testing::TestParamInfo<KnobSet>& info) {
  return info.param.hash_hex();
}

INSTANTIATE_TEST_SUITE_P(
    Sample, CombinedParity,
    ::testing::ValuesIn(test::runnable_stratified_knob_sets(KernelKind::kCombined, 50, 1)),
    knob_name);

// The vector voxel loop (voxel_vector), which the stratified sample reaches only a few times:
// each block loop form, both widths, both projection-map updates.
std::vector<KnobSet> voxel_vector_forms() {
  return test::parsed_knob_sets(
      KernelKind::kCombined,
      {"entryid_loop=wi,entryid_num_wi=64,xyz_loop=loop,xyz_flat=1,voxel_vector=16",
       "entryid_loop=wg,xyz_loop=loop,xyz_flat=1,voxel_vector=8,sdf_race=race",
       "entryid_loop=loop,xyz_loop=loop,xyz_flat=1,voxel_vector=16,xyz_unroll=2"});
}

INSTANTIATE_TEST_SUITE_P(VoxelVector, CombinedParity, ::testing::ValuesIn(voxel_vector_forms()),
                         knob_name);

}  // namespace
}  // namespace kf
