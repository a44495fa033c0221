// The parity sweeps leave out the knob sets the device cannot run (parity_fixture.hpp); these
// tests make sure what is left is still the sample the issue asks for, and say what was left out.
#include <gtest/gtest.h>

#include <iostream>

#include "knobfusion/backend/opencl/knobs/knob_space.hpp"
#include "parity_fixture.hpp"

namespace kf {
namespace {

TEST(ParityCoverage, EverySampledKernelKeepsFiftyRunnableSets) {
  KF_REQUIRE_OPENCL();
  for (KernelKind kind : {KernelKind::kFusion, KernelKind::kCombined, KernelKind::kIcp}) {
    const std::vector<KnobSet> sample = test::runnable_stratified_knob_sets(kind, 50, 1);
    EXPECT_EQ(sample.size(), 50u) << kernel_kind_name(kind);
    for (const KnobSet& set : sample) {
      EXPECT_FALSE(broken_rule(set).has_value()) << set.to_string();
      EXPECT_FALSE(test::parity_device_refuses(set)) << set.to_string();
    }
  }
}

TEST(ParityCoverage, RayCastingSweepsEveryValidSetTheDeviceRuns) {
  KF_REQUIRE_OPENCL();
  const std::vector<KnobSet> valid = enumerate_knob_sets(KernelKind::kRaycast, true);
  const std::vector<KnobSet> runnable = test::runnable_knob_sets(valid);
  std::size_t refused = 0;
  for (const KnobSet& set : valid) refused += test::parity_device_refuses(set);
  EXPECT_EQ(runnable.size() + refused, valid.size());
  // Ray casting's caches are small (hash and voxel caches of a work-group): a device that
  // refuses more than a few of its designs would leave the sweep short of the paper's 384.
  EXPECT_GE(runnable.size(), 384u) << refused << " of " << valid.size() << " refused";
  std::cout << "ray casting: " << runnable.size() << " of " << valid.size()
            << " valid sets run on this device\n";
}

}  // namespace
}  // namespace kf
