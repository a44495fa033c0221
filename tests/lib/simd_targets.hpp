#pragma once
// Parity tests run once per SIMD target the machine supports (the lane code of each target
// against the scalar reference), not only on the best one.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "knobfusion/core/simd_target.hpp"

namespace kf::test {

// The lane targets (all supported but the scalar reference), least capable first.
inline std::vector<SimdTarget> lane_simd_targets() {
  std::vector<SimdTarget> out;
  for (SimdTarget t : supported_simd_targets())
    if (t != SimdTarget::kScalar) out.push_back(t);
  return out;
}

// Selects a target for one scope, then goes back to the best one.
class ScopedSimdTarget {
 public:
  explicit ScopedSimdTarget(SimdTarget t) { select_simd_target(simd_target_name(t)); }
  ~ScopedSimdTarget() { select_simd_target("auto"); }
  ScopedSimdTarget(const ScopedSimdTarget&) = delete;
  ScopedSimdTarget& operator=(const ScopedSimdTarget&) = delete;
};

// For INSTANTIATE_TEST_SUITE_P(..., ValuesIn(lane_simd_targets()), SimdTargetParamName).
inline std::string SimdTargetParamName(const ::testing::TestParamInfo<SimdTarget>& info) {
  return std::string(simd_target_name(info.param));
}

}  // namespace kf::test
