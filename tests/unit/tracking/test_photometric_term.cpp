// shared/photometric.h: the photometric residual and its Jacobian (checked against central
// differences of the residual itself), and the cases that give no term.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/shared/photometric.h"

namespace kf {
namespace {

// A reference camera of 64x48 pixels seeing a linear intensity ramp: bilinear interpolation
// reproduces it exactly and its gradient is the constant one stored, so central differences of
// the residual must equal the analytic Jacobian up to float rounding.
struct TexturedView {
  PinholeIntrinsics K{64, 48, 50.f, 52.f, 31.5f, 23.5f};
  static constexpr float kGx = 0.004f, kGy = -0.007f;
  std::vector<float> intensity, grad_x, grad_y;
  static float at(float u, float v) { return 0.45f + kGx * u + kGy * v; }
  TexturedView() {
    for (int y = 0; y < K.height; ++y)
      for (int x = 0; x < K.width; ++x) {
        intensity.push_back(at(static_cast<float>(x), static_cast<float>(y)));
        grad_x.push_back(kGx);
        grad_y.push_back(kGy);
      }
  }
  bool term(const Eigen::Vector3f& p_C, float intensity_C, const Pose& T_W_C, const Pose& T_W_V,
            float J[6], float& r, kf_photometric_params params = {1.0f, 0.0f, 0.0f}) const {
    return kf_photometric_term({p_C.x(), p_C.y(), p_C.z()}, intensity_C, to_kf_pose(T_W_C),
                               to_kf_pose(T_W_V.inverse()), to_kf_intrinsics(K), intensity.data(),
                               grad_x.data(), grad_y.data(), params, J, &r) != 0;
  }
};

TEST(PhotometricTerm, JacobianMatchesCentralDifferences) {
  const TexturedView view;
  const Pose T_W_V = se3_exp((Vector6d() << 0.1, -0.05, 0.2, 0.02, -0.03, 0.01).finished());
  const Pose T_W_C =
      T_W_V * se3_exp((Vector6d() << 0.02, 0.01, -0.03, 0.01, 0.015, -0.02).finished());
  int checked = 0;
  for (const Eigen::Vector3f& p_C :
       {Eigen::Vector3f(0.1f, -0.05f, 1.2f), Eigen::Vector3f(-0.2f, 0.1f, 1.5f),
        Eigen::Vector3f(0.05f, 0.2f, 0.9f)}) {
    float J[6], r;
    ASSERT_TRUE(view.term(p_C, 0.4f, T_W_C, T_W_V, J, r));
    const double h = 1e-4;
    for (int k = 0; k < 6; ++k) {
      Vector6d step = Vector6d::Zero();
      step[k] = h;
      float J_unused[6], r_plus, r_minus;
      ASSERT_TRUE(view.term(p_C, 0.4f, T_W_C * se3_exp(step), T_W_V, J_unused, r_plus));
      ASSERT_TRUE(view.term(p_C, 0.4f, T_W_C * se3_exp(-step), T_W_V, J_unused, r_minus));
      const double numeric = (r_plus - r_minus) / (2 * h);
      EXPECT_NEAR(J[k], numeric, 2e-3 * std::abs(numeric) + 2e-4) << "component " << k;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 18);
}

TEST(PhotometricTerm, ResidualIsTheReferenceMinusTheFrameIntensity) {
  const TexturedView view;
  const Pose I = Pose::Identity();
  const Eigen::Vector3f p_C = view.K.backproject(20.f, 10.f, 1.f);
  float J[6], r;
  ASSERT_TRUE(view.term(p_C, 0.25f, I, I, J, r));
  EXPECT_NEAR(r, TexturedView::at(20.f, 10.f) - 0.25f, 1e-6f);
}

TEST(PhotometricTerm, NoTermOutsideTheViewOnInvalidPixelsFlatTextureOrOutliers) {
  TexturedView view;
  const Pose I = Pose::Identity();
  float J[6], r;
  EXPECT_FALSE(view.term({0.f, 0.f, -1.f}, 0.5f, I, I, J, r));                     // behind
  EXPECT_FALSE(view.term(view.K.backproject(70.f, 10.f, 1.f), 0.5f, I, I, J, r));  // outside
  EXPECT_FALSE(view.term(view.K.backproject(20.f, 10.f, 1.f), -1.f, I, I, J, r));  // no I_C
  EXPECT_FALSE(view.term(view.K.backproject(20.f, 10.f, 1.f), 0.5f, I, I, J, r, {0.01f, 0.f, 0.f}));
  EXPECT_FALSE(view.term(view.K.backproject(20.f, 10.f, 1.f), 0.5f, I, I, J, r, {1.f, 1e-3f, 0.f}));
  view.intensity[21 + 10 * 64] = -1.f;  // a pixel without intensity in the footprint
  EXPECT_FALSE(view.term(view.K.backproject(20.5f, 10.5f, 1.f), 0.5f, I, I, J, r));
  const Pose nan_pose = se3_exp(Vector6d::Constant(std::nan("")));
  EXPECT_FALSE(view.term(view.K.backproject(20.f, 10.f, 1.f), 0.5f, nan_pose, I, J, r));
}

// Huber weights (IRLS): a residual beyond delta has weight delta / |r|, folded in as sqrt(w)
// J and sqrt(w) r; within delta (or with delta 0, off) the term is the unweighted one.
TEST(PhotometricTerm, HuberWeightScalesTheTermBySqrtOfTheWeightBeyondItsScale) {
  const TexturedView view;
  const Pose I = Pose::Identity();
  const Eigen::Vector3f p_C = view.K.backproject(20.f, 10.f, 1.f);
  float J0[6], r0;
  ASSERT_TRUE(view.term(p_C, 0.1f, I, I, J0, r0, {1.0f, 0.0f, 0.0f}));
  ASSERT_GT(std::abs(r0), 0.1f);
  float J[6], r;
  ASSERT_TRUE(view.term(p_C, 0.1f, I, I, J, r, {1.0f, 0.0f, std::abs(r0) * 2}));  // within
  EXPECT_EQ(r, r0);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(J[k], J0[k]);
  const float delta = std::abs(r0) / 4;  // w = 1/4: sqrt(w) = 1/2
  ASSERT_TRUE(view.term(p_C, 0.1f, I, I, J, r, {1.0f, 0.0f, delta}));
  EXPECT_FLOAT_EQ(r, r0 * 0.5f);
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(J[k], J0[k] * 0.5f);
}

}  // namespace
}  // namespace kf
