#pragma once
// The photometric terms of one row of a pyramid level (shared/photometric.h's
// kf_photometric_term for every pixel with depth and selected intensity), in Highway lanes with
// the scalar function's float operations in the same order, or pixel by pixel through the
// function itself for KF_SIMD=scalar: the same terms, bit for bit, on every target
// (tests/unit/cpu_backend/test_photometric_lanes.cpp). They go into IcpRowTerms (weight 1) so
// that IcpSums adds them in its target-independent layout.
#include <vector>

#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

struct PhotometricTermInputs {
  const float* depth = nullptr;  // the frame's depth and intensity, row-major
  const float* intensity = nullptr;
  const float* intensity_V = nullptr;  // the reference's intensity and gradients
  const float* grad_x_V = nullptr;
  const float* grad_y_V = nullptr;
  int width = 0;
  kf_pose T_W_C, T_V_W;
  kf_intrinsics K, K_V;
  kf_photometric_params params;
  const float* ray_x = nullptr;  // kf_backproject's (x - cx) / fx per column
};

class PhotometricTermContext {
 public:
  // Throws kf::Error when the images do not have their cameras' sizes (check_photometric_level).
  PhotometricTermContext(const PhotometricLevelData& level, const Pose& T_W_C,
                         const kf_photometric_params& params);

  // The accepted terms of row y (out.count of them), zero-padded: the lane code, or
  // row_terms_scalar for KF_SIMD=scalar.
  void row_terms(int y, IcpRowTerms& out) const;
  void row_terms_scalar(int y, IcpRowTerms& out) const;

 private:
  std::vector<float> ray_x_;
  PhotometricTermInputs in_;
};

}  // namespace kf
