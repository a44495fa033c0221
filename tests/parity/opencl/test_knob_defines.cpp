// The -D options a knob set builds with: FPGA-only knobs (attributes, load caches) reach only
// the Intel FPGA compiler, so on other devices sets that differ only in them share one build.
#include <gtest/gtest.h>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"

namespace kf {
namespace {

TEST(KnobDefines, FpgaOnlyKnobsReachOnlyTheFpgaCompiler) {
  const KnobSet a = KnobSet::parse(KernelKind::kRaycast, "hash_clcache=0,voxel_clcache=0");
  const KnobSet b = KnobSet::parse(KernelKind::kRaycast, "hash_clcache=1,voxel_clcache=1");
  EXPECT_EQ(a.cl_defines(false), b.cl_defines(false));
  EXPECT_EQ(a.cl_defines(false).find("CLCACHE"), std::string::npos);
  EXPECT_NE(a.cl_defines(true), b.cl_defines(true));
  EXPECT_NE(a.cl_defines(true).find("-DKF_HASH_CLCACHE=0"), std::string::npos);
  EXPECT_NE(a.cl_defines(true).find("-DKF_INTEL_FPGA=1"), std::string::npos);

  const KnobSet c = KnobSet::parse(KernelKind::kFusion, "xyz_loop=loop,entryid_loop=wi");
  const KnobSet d =
      KnobSet::parse(KernelKind::kFusion, "simd=2,compute_units=2,xyz_loop=wi,entryid_loop=wg");
  const KnobSet e = KnobSet::parse(KernelKind::kFusion, "xyz_loop=wi,entryid_loop=wg");
  EXPECT_EQ(e.cl_defines(false), d.cl_defines(false));
  EXPECT_NE(e.cl_defines(true), d.cl_defines(true));
  EXPECT_NE(c.cl_defines(false), e.cl_defines(false));  // xyz_loop is not FPGA-only
}

TEST(KnobDefines, EveryOtherKnobIsPassed) {
  const KnobSet a = KnobSet::parse(KernelKind::kRaycast, "interpolate=1,ray_vector=8");
  const std::string defines = a.cl_defines(false);
  EXPECT_NE(defines.find("-DKF_INTERPOLATE=1 "), std::string::npos);
  EXPECT_NE(defines.find("-DKF_RAY_VECTOR=8 "), std::string::npos);
  EXPECT_EQ(defines.find("-DKF_INTEL_FPGA"), std::string::npos);
}

}  // namespace
}  // namespace kf
