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

TEST(ParityCoverage, RayCastingSweepsThePaperSpaceAndSamplesTheVectorForms) {
  KF_REQUIRE_OPENCL();
  const std::vector<KnobSet> sweep = test::raycast_parity_sets();
  std::size_t paper = 0, vector_forms = 0, refused = 0;
  for (const KnobSet& set : sweep) {
    EXPECT_FALSE(broken_rule(set).has_value()) << set.to_string();
    (set.get("ray_vector") == 1 ? paper : vector_forms) += 1;
    refused += test::parity_device_refuses(set);
  }
  EXPECT_EQ(paper, 384u);  // every valid set of the paper's space
  EXPECT_EQ(vector_forms, test::kRaycastVectorSample);
  // Ray casting's caches are small: a device that refuses any of these would leave the sweep
  // short of the paper's 384.
  EXPECT_EQ(refused, 0u);
  std::cout << "ray casting: " << sweep.size() - refused << " of " << sweep.size()
            << " sets run on this device\n";
}

}  // namespace
}  // namespace kf
