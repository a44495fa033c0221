// The per-point weights of shared/icp.h and how kf_icp_point_term folds them into J and r.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/shared/icp.h"

namespace kf {
namespace {

TEST(PointWeight, HuberIsOneInsideAndDecaysAsOneOverR) {
  EXPECT_FLOAT_EQ(kf_huber_weight(0.004f, 0.01f), 1.0f);
  EXPECT_FLOAT_EQ(kf_huber_weight(-0.02f, 0.01f), 0.5f);
  EXPECT_FLOAT_EQ(kf_huber_weight(0.5f, 0.0f), 1.0f);  // delta 0: off
}

TEST(PointWeight, TukeyFallsToZeroAtTheCutOff) {
  EXPECT_FLOAT_EQ(kf_tukey_weight(0.0f, 0.02f), 1.0f);
  EXPECT_FLOAT_EQ(kf_tukey_weight(0.01f, 0.02f), 0.5625f);  // (1 - 1/4)^2
  EXPECT_FLOAT_EQ(kf_tukey_weight(-0.02f, 0.02f), 0.0f);
  EXPECT_FLOAT_EQ(kf_tukey_weight(0.3f, 0.0f), 1.0f);  // c 0: off
}

TEST(PointWeight, DepthWeightIsQuadraticBetweenNearAndFar) {
  kf_icp_params p{0.01f, -2.f, 1, 1};
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.05f, 2.0f), 1.0f);  // everything off
  p.depth_weight_near_m = 1.0f;
  p.depth_weight_far_m = 3.0f;
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.0f, 0.5f), 1.0f);   // nearer than near: clamped
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.0f, 2.0f), 0.25f);  // (1 - 1/2)^2
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.0f, 4.0f), 0.0f);
  p.robust_kernel = KF_ICP_ROBUST_HUBER;
  p.robust_scale_m = 0.01f;
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.04f, 2.0f), 0.25f * 0.25f);  // product
}

TEST(PointWeight, NoiseWeightIsTheInverseVarianceRatioAndNeverZero) {
  EXPECT_NEAR(kf_kinect_axial_sigma(1.0f), 0.0012f + 0.0019f * 0.36f, 1e-7f);
  kf_icp_params p{0.01f, -2.f, 1, 1};
  p.noise_ref_depth_m = 1.0f;
  EXPECT_FLOAT_EQ(kf_icp_point_weight(p, 0.0f, 0.6f), 1.0f);  // nearer than the reference
  const float ratio = kf_kinect_axial_sigma(1.0f) / kf_kinect_axial_sigma(2.0f);
  EXPECT_NEAR(kf_icp_point_weight(p, 0.0f, 2.0f), ratio * ratio, 1e-6f);
  EXPECT_NEAR(kf_icp_point_weight(p, 0.0f, 2.0f), 0.0965f, 1e-3f);
  EXPECT_GT(kf_icp_point_weight(p, 0.0f, 5.0f), 0.0f);
  EXPECT_LT(kf_icp_point_weight(p, 0.0f, 3.0f), kf_icp_point_weight(p, 0.0f, 2.5f));
}

// A plane z = 1 (normal -z) seen by an 8x8 camera at the origin.
struct PlaneModel {
  PinholeIntrinsics K{8, 8, 4.f, 4.f, 3.5f, 3.5f};
  std::vector<kf_float4> points, normals;
  PlaneModel() {
    for (int y = 0; y < K.height; ++y)
      for (int x = 0; x < K.width; ++x) {
        const Eigen::Vector3f p = K.backproject(static_cast<float>(x), static_cast<float>(y), 1.f);
        points.push_back({p.x(), p.y(), p.z(), 1.f});
        normals.push_back({0.f, 0.f, -1.f, 1.f});
      }
  }
  int term(kf_icp_params params, float depth_m, float J[6], float* r) const {
    const kf_pose I = to_kf_pose(Pose::Identity());
    return kf_icp_point_term(kf_f3(0.f, 0.f, depth_m), kf_float4{0, 0, -1, 1}, I, I,
                             to_kf_intrinsics(K), points.data(), normals.data(), params, J, r);
  }
};

TEST(PointTerm, FoldsTheSquareRootOfTheWeightIntoJacobianAndResidual) {
  const PlaneModel model;
  const kf_icp_params plain{0.01f, -2.f, 1, 1};
  float J0[6], r0;
  ASSERT_EQ(model.term(plain, 1.005f, J0, &r0), 1);
  EXPECT_NEAR(r0, -0.005f, 1e-6f);  // n . (p - q) with n = -z
  kf_icp_params huber = plain;
  huber.robust_kernel = KF_ICP_ROBUST_HUBER;
  huber.robust_scale_m = 0.002f;  // w = 0.002 / 0.005 = 0.4
  float J[6], r;
  ASSERT_EQ(model.term(huber, 1.005f, J, &r), 1);
  const float s = std::sqrt(0.4f);
  EXPECT_NEAR(r, s * r0, 1e-6f);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(J[i], s * J0[i], 1e-6f) << i;
}

TEST(PointTerm, TukeyRejectsMatchesBeyondItsCutOff) {
  const PlaneModel model;
  kf_icp_params tukey{0.01f, -2.f, 1, 1};
  tukey.robust_kernel = KF_ICP_ROBUST_TUKEY;
  tukey.robust_scale_m = 0.004f;
  float J[6], r;
  EXPECT_EQ(model.term(tukey, 1.002f, J, &r), 1);
  EXPECT_EQ(model.term(tukey, 1.006f, J, &r), 0);  // |r| = 6 mm > c, but inside the gate
}

TEST(PointTerm, NonFinitePoseIsNoMatchAndReadsNothing) {
  const PlaneModel model;
  Pose T = Pose::Identity();
  T.translation().x() = std::nan("");
  const kf_pose T_nan = to_kf_pose(T), I = to_kf_pose(Pose::Identity());
  const kf_icp_params params{0.01f, -2.f, 1, 1};
  float J[6], r;
  // The NaN projection must fail the bounds test rather than become an index (crash).
  EXPECT_EQ(kf_icp_point_term(kf_f3(0.f, 0.f, 1.f), kf_float4{0, 0, -1, 1}, T_nan, I,
                              to_kf_intrinsics(model.K), model.points.data(), model.normals.data(),
                              params, J, &r),
            0);
  EXPECT_EQ(kf_icp_point_term(kf_f3(0.f, 0.f, 1.f), kf_float4{0, 0, -1, 1}, I, T_nan,
                              to_kf_intrinsics(model.K), model.points.data(), model.normals.data(),
                              params, J, &r),
            0);
}

}  // namespace
}  // namespace kf
