#pragma once
// The ICP point terms of one row of a pyramid level: for every pixel with a reading, shared/
// icp.h's kf_icp_point_term (and the Huber weight). A row at a time in Highway lanes (any lane
// count, the target chosen at run time: core/simd_target.hpp), each lane doing exactly that
// function's float operations in the same order (tests/unit/cpu_backend compares every term
// with the shared function, bit for bit, on every target); for KF_SIMD=scalar the shared
// function itself, pixel by pixel.
#include <algorithm>
#include <vector>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/shared/icp.h"
#include "knobfusion/shared/types.h"

namespace kf {

// The accepted terms of one row, structure of arrays: pixel x, Jacobian, residual, weight.
// After a row, the arrays hold `count` terms followed by at least kIcpTermPadding zeros (the
// reduction reads whole groups of kIcpTermPadding terms).
inline constexpr int kIcpTermPadding = 16;

// Rows per TBB task over a level `width` pixels wide: tasks of at least ~4k pixels, so that the
// coarse levels are not split at all.
inline int icp_row_grain(int width) {
  return std::max(1, 4096 / std::max(1, width));
}

struct IcpRowTerms {
  std::vector<int> x;
  std::vector<float> J[6], r, w;
  int count = 0;

  void reserve(int width);  // room for a row of `width` pixels and the padding
  void pad();               // zeroes the kIcpTermPadding terms after the row's count
};

// What every row of a level shares, as the lane code reads it: the level's images, the poses
// and intrinsics as shared/ structs, per-column rays.
struct IcpTermInputs {
  const float* depth = nullptr;          // the level's depth, row-major
  const kf_float4* normals_C = nullptr;  // its camera-frame normals, or null
  const kf_float4* model_points_W = nullptr;
  const kf_float4* model_normals_W = nullptr;
  int width = 0;
  kf_pose T_W_C, T_V_W;
  kf_intrinsics K, K_V;
  kf_icp_params params;
  float huber_delta_m = 0.f;
  const float* ray_x = nullptr;  // kf_backproject's (x - cx) / fx per column
};

class IcpTermContext {
 public:
  IcpTermContext(const IcpLevelData& level, const Pose& T_W_C, const IcpPassSettings& settings);

  // Fills `out` with the accepted terms of row y (out.count of them), zero-padded: the lane
  // code, or row_terms_scalar for KF_SIMD=scalar.
  void row_terms(int y, IcpRowTerms& out) const;
  // The same, one pixel at a time through the shared function (the reference).
  void row_terms_scalar(int y, IcpRowTerms& out) const;

 private:
  const IcpLevelData& level_;
  std::vector<float> ray_x_;
  IcpTermInputs in_;
};

}  // namespace kf
