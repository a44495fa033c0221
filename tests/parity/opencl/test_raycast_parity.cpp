// Ray Casting on the OpenCL device against the CPU backend: every valid knob set of the paper's
// space (ray_vector = 1: 384) and a stratified sample of 64 of our ray_vector forms (8 or 16 rays
// a work-item: 384 more valid sets, each a PoCL build of a few seconds), those the device runs
// (ParityCoverage checks the counts); the same map (uploaded from the CPU's), the same view;
// hits and points must agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "parity_fixture.hpp"

namespace kf {
namespace {

struct Reference {
  std::unique_ptr<CpuMapBackend> cpu;
};

// One CPU-fused map per scene, shared by all knob sets.
CpuMapBackend& reference(const test::ParityScene& scene) {
  static std::map<std::string, std::unique_ptr<CpuMapBackend>> cache;
  auto& slot = cache[scene.name];
  if (!slot) {
    slot = std::make_unique<CpuMapBackend>(test::parity_map_config());
    test::fuse_scene(*slot, scene);
  }
  return *slot;
}

RaycastSettings settings_of(const KnobSet& k) {
  RaycastSettings s;
  s.interpolate = k.get("interpolate") != 0;
  s.refine = k.get("refine") != 0;
  s.minmax = k.get("minmax");
  return s;
}

class RaycastParity : public ::testing::TestWithParam<KnobSet> {};

TEST_P(RaycastParity, PointsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  for (const test::ParityScene* scene : test::parity_scenes()) {
    CpuMapBackend& cpu = reference(*scene);
    const MapFrame view{&scene->view.depth, nullptr, scene->K, scene->view.T_W_C};
    cpu.select_visible(scene->K, view.T_W_C);  // every allocated block in view
    RaycastResult expected;
    cpu.raycast(scene->K, view.T_W_C, settings_of(GetParam()), expected);

    OpenClMapKnobs knobs;
    knobs.raycast = GetParam();
    OpenClMapBackend device(test::parity_map_config(), test::parity_device(), knobs, scene->K.width,
                            scene->K.height);
    device.map().copy_from(cpu.map());
    device.upload_map();
    device.select_visible(scene->K, view.T_W_C);
    RaycastResult got;
    device.raycast(scene->K, view.T_W_C, settings_of(GetParam()), got);

    const test::PointDiff d = test::compare_points(expected.points_W, got.points_W, 1e-4);
    EXPECT_GT(d.hits_a, static_cast<long>(expected.points_W.size() / 2)) << scene->name;
    EXPECT_EQ(d.hit_mismatch, 0) << scene->name;
    EXPECT_LT(d.max_distance_m, 1e-4) << scene->name << " (0.01 voxel)";
    const test::PointDiff n = test::compare_points(expected.normals_W, got.normals_W, 1e-3);
    EXPECT_EQ(n.hit_mismatch, 0) << scene->name;
    EXPECT_LT(n.max_distance_m, 1e-3) << scene->name;
  }
}

// The model's colour at the ray cast's points (map_support.cl's model_colors): the device's
// points sampled on the device and, the same points, by the CPU backend on the same map.
TEST(ModelColorParity, ColoursAtTheDevicesPointsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  for (const test::ParityScene* scene : test::parity_scenes()) {
    MapConfig config = test::parity_map_config();
    config.with_color = true;
    CpuMapBackend cpu(config);
    const ColorImage color = test::parity_color(scene->K);
    test::fuse_scene(cpu, *scene, &color);
    OpenClMapBackend device(config, test::parity_device(), OpenClMapKnobs{}, scene->K.width,
                            scene->K.height);
    device.map().copy_from(cpu.map());
    device.upload_map();
    device.select_visible(scene->K, scene->view.T_W_C);
    RaycastResult got;
    device.raycast(scene->K, scene->view.T_W_C, RaycastSettings{}, got);
    device.sample_model_colors(got);
    RaycastResult expected = got;
    expected.colors = Image<Float4>();
    cpu.sample_model_colors(expected);

    long coloured = 0, mismatched = 0;
    float max_diff = 0;
    for (std::size_t i = 0; i < got.colors.size(); ++i) {
      const Float4 a = expected.colors.data()[i], b = got.colors.data()[i];
      coloured += a.w > 0;
      mismatched += a.w != b.w;
      if (a.w > 0 && b.w > 0)
        max_diff =
            std::max({max_diff, std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
    }
    EXPECT_GT(coloured, static_cast<long>(got.colors.size() / 2)) << scene->name;
    EXPECT_EQ(mismatched, 0) << scene->name;
    EXPECT_LT(max_diff, 1e-3f) << scene->name << " (0-255 units)";
  }
}

std::string knob_name(const ::testing::TestParamInfo<KnobSet>& info) {
  return info.param.hash_hex();
}

INSTANTIATE_TEST_SUITE_P(All, RaycastParity,
                         ::testing::ValuesIn(test::runnable_knob_sets(test::raycast_parity_sets())),
                         knob_name);

}  // namespace
}  // namespace kf
