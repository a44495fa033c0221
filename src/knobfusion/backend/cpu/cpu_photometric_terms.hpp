#pragma once
// The photometric terms of one row of a pyramid level (shared/photometric.h's
// kf_photometric_term for every pixel with depth and selected intensity), in Highway lanes with
// the scalar function's float operations in the same order, over the level's candidate pixels
// gathered once (PhotometricPoints), or pixel by pixel through the function itself for
// KF_SIMD=scalar: the same terms, bit for bit, on every target
// (tests/unit/cpu_backend/test_photometric_lanes.cpp). They go into IcpRowTerms (weight 1) so
// that IcpSums adds them in its target-independent layout.
#include <cstdint>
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

// The pixels of a level that can carry a term (depth > 0 and selected intensity), row by row,
// with their camera-frame points (kf_backproject's values) and intensities: the same for every
// iteration at that level, so they are gathered once and the lane code runs over these alone
// instead of every pixel (most have no selected intensity).
struct PhotometricPoints {
  int stride = 0;  // row y's points are at [y * stride, y * stride + count[y])
  std::vector<int> count, x;
  std::vector<float> p_C[3], intensity;
  std::uint64_t data_version = 0;  // the level's they were gathered from (0: none)
};

class PhotometricTermContext {
 public:
  // Throws kf::Error when the images do not have their cameras' sizes (check_photometric_level).
  // With `cache`, the points are kept there and gathered again only when the level's
  // data_version differs from theirs (or is 0, unknown).
  PhotometricTermContext(const PhotometricLevelData& level, const Pose& T_W_C,
                         const kf_photometric_params& params, PhotometricPoints* cache = nullptr);

  // The accepted terms of row y (out.count of them), zero-padded: the lane code, or
  // row_terms_scalar for KF_SIMD=scalar.
  void row_terms(int y, IcpRowTerms& out) const;
  void row_terms_scalar(int y, IcpRowTerms& out) const;

 private:
  std::vector<float> ray_x_;
  PhotometricTermInputs in_;
  PhotometricPoints own_points_;
  const PhotometricPoints* points_ = nullptr;
};

}  // namespace kf
