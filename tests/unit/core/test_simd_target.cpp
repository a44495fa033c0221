#include "knobfusion/core/simd_target.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "knobfusion/core/error.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

TEST(SimdTarget, ScalarAndBaselineAlwaysRun) {
  const auto targets = supported_simd_targets();
  ASSERT_GE(targets.size(), 2u);
  EXPECT_EQ(targets[0], SimdTarget::kScalar);
  EXPECT_EQ(targets[1], SimdTarget::kBaseline);
  EXPECT_TRUE(std::is_sorted(targets.begin(), targets.end()));
}

TEST(SimdTarget, AutoIsTheBestSupported) {
  select_simd_target("auto");
  EXPECT_EQ(active_simd_target(), supported_simd_targets().back());
}

TEST(SimdTarget, EverySupportedTargetCanBeSelected) {
  for (SimdTarget t : supported_simd_targets()) {
    select_simd_target(simd_target_name(t));
    EXPECT_EQ(active_simd_target(), t);
    EXPECT_EQ(simd_use_scalar(), t == SimdTarget::kScalar);
    EXPECT_NE(active_simd_description().find(simd_target_name(t)), std::string::npos);
  }
  select_simd_target("auto");
}

TEST(SimdTarget, UnknownNameIsAnErrorNamingIt) {
  try {
    select_simd_target("avx1024");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("avx1024"), std::string::npos) << e.what();
  }
}

TEST(SimdTarget, UnsupportedTargetIsAnErrorAndKeepsTheSelection) {
  select_simd_target("baseline");
  const auto targets = supported_simd_targets();
  for (SimdTarget t : {SimdTarget::kAvx2, SimdTarget::kAvx512}) {
    if (std::find(targets.begin(), targets.end(), t) != targets.end()) continue;
    EXPECT_THROW(select_simd_target(simd_target_name(t)), Error);
    EXPECT_EQ(active_simd_target(), SimdTarget::kBaseline);
  }
  select_simd_target("auto");
}

}  // namespace
}  // namespace kf
