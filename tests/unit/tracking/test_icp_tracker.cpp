#include <gtest/gtest.h>

#include <cmath>

#include "analytic_depth.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/tracking/icp_tracker.hpp"

namespace kf {
namespace {

test::SphereAndWall two_spheres() {
  test::SphereAndWall scene;
  scene.second_sphere = std::make_pair(Eigen::Vector3d(0.45, -0.25, 1.9), 0.2);
  return scene;
}

PinholeIntrinsics intrinsics() {
  return {320, 240, 262.5f, 262.5f, 159.5f, 119.5f};
}

MapConfig map_config() {
  MapConfig c;
  c.num_buckets = 0x10000;
  c.excess_size = 0x4000;
  c.num_blocks = 0x8000;
  return c;
}

// The model cast from T_model; the frame observed from T_true; tracking from T_model.
TrackingResult track_motion(const Pose& T_model, const Pose& T_true, IcpTrackerConfig config = {}) {
  const test::SphereAndWall scene = two_spheres();
  const PinholeIntrinsics K = intrinsics();
  CpuMapBackend map(map_config());
  const DepthImage model_depth = scene.render(K, T_model);
  const MapFrame frame{&model_depth, nullptr, K, T_model};
  map.allocate(frame);
  map.integrate(frame);
  RaycastResult model;
  map.raycast(K, T_model, RaycastSettings{}, model);

  DepthPyramid pyramid;
  build_depth_pyramid(scene.render(K, T_true), K, config.num_levels, pyramid);
  CpuIcpBackend icp;
  IcpTracker tracker(config, icp);
  return tracker.track(pyramid, model, T_model);
}

Pose motion(double tx, double ty, double tz, double rx, double ry, double rz) {
  Vector6d xi;
  xi << tx, ty, tz, rx, ry, rz;
  return se3_exp(xi);
}

TEST(IcpTracker, RecoversSmallSixDofMotion) {
  const Pose T_model = Pose::Identity();
  const Pose T_true = motion(0.012, -0.008, 0.015, 0.01, -0.015, 0.02);
  const TrackingResult r = track_motion(T_model, T_true);
  ASSERT_TRUE(r.ok) << r.failure;
  const Pose error = T_true.inverse() * r.T_W_C;
  EXPECT_LT(error.translation().norm(), 0.001);
  EXPECT_LT(rotation_angle_rad(error), 0.001);
  EXPECT_GT(r.inlier_ratio, 0.8);
}

TEST(IcpTracker, IdentityMotionStaysPut) {
  const TrackingResult r = track_motion(Pose::Identity(), Pose::Identity());
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_LT(r.T_W_C.translation().norm(), 2e-4);
  EXPECT_LT(r.residual_rms_m, 1e-3);
}

TEST(IcpTracker, RobustWeightsAndNormalGateAlsoConverge) {
  IcpTrackerConfig config;
  config.robust_kernel = RobustKernel::kHuber;
  config.robust_fine_m = 0.01f;
  config.max_normal_angle_deg = 30.f;
  const Pose T_true = motion(-0.01, 0.01, -0.01, -0.012, 0.01, -0.01);
  const TrackingResult r = track_motion(Pose::Identity(), T_true, config);
  ASSERT_TRUE(r.ok) << r.failure;
  const Pose error = T_true.inverse() * r.T_W_C;
  EXPECT_LT(error.translation().norm(), 0.001);
  EXPECT_LT(rotation_angle_rad(error), 0.001);
}

TEST(IcpTracker, TukeyAndDepthWeightsConverge) {
  IcpTrackerConfig config;
  config.robust_kernel = RobustKernel::kTukey;
  config.robust_coarse_m = 0.1f;
  config.robust_fine_m = 0.02f;
  config.depth_weight_near_m = 0.2f;
  config.depth_weight_far_m = 3.0f;
  const Pose T_true = motion(0.01, -0.012, 0.008, 0.015, -0.01, 0.01);
  const TrackingResult r = track_motion(Pose::Identity(), T_true, config);
  ASSERT_TRUE(r.ok) << r.failure;
  const Pose error = T_true.inverse() * r.T_W_C;
  EXPECT_LT(error.translation().norm(), 0.001);
  EXPECT_LT(rotation_angle_rad(error), 0.001);
  EXPECT_GT(r.inlier_ratio, 0.8);  // reported unweighted, whatever the solve's weights
}

TEST(IcpTracker, WeightsThatLeaveNothingToSolveWithFail) {
  IcpTrackerConfig config;
  config.depth_weight_near_m = 0.2f;
  config.depth_weight_far_m = 1.0f;  // the whole scene lies beyond 1.2 m: every weight is 0
  const TrackingResult r = track_motion(Pose::Identity(), motion(0.002, 0, 0, 0, 0, 0), config);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("nonzero weight"), std::string::npos) << r.failure;
  EXPECT_EQ(r.solve_matches, 0);
  EXPECT_GT(r.inlier_ratio, 0.8);  // unweighted, the frame agrees with the map
}

TEST(IcpTracker, ResidualAboveTheLimitFails) {
  IcpTrackerConfig config;
  config.max_residual_rms_m = 1e-7;  // below what float geometry reaches
  const TrackingResult r = track_motion(Pose::Identity(), motion(0.005, 0, 0, 0, 0, 0), config);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("residual"), std::string::npos) << r.failure;
  EXPECT_GT(r.residual_rms_m, 1e-7);
}

TEST(IcpTracker, PlaneAloneIsIllConditioned) {
  // A wall constrains only 3 of the 6 degrees of freedom: sliding along it and turning about
  // its normal leave the residuals unchanged, so the 6x6 system is singular.
  test::SphereAndWall scene;
  scene.with_sphere = false;
  const PinholeIntrinsics K = intrinsics();
  CpuMapBackend map(map_config());
  const DepthImage depth = scene.render(K, Pose::Identity());
  map.allocate({&depth, nullptr, K, Pose::Identity()});
  map.integrate({&depth, nullptr, K, Pose::Identity()});
  RaycastResult model;
  map.raycast(K, Pose::Identity(), RaycastSettings{}, model);
  DepthPyramid pyramid;
  build_depth_pyramid(depth, K, 5, pyramid);
  CpuIcpBackend icp;
  IcpTracker tracker({}, icp);
  const TrackingResult r = tracker.track(pyramid, model, Pose::Identity());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("ill-conditioned"), std::string::npos) << r.failure;
  EXPECT_LT(r.condition, 1e-7);
  EXPECT_GT(r.inlier_ratio, 0.8);  // it is the conditioning, not the matching, that fails
  EXPECT_TRUE(is_valid_pose(r.T_W_C));
}

TEST(IcpTracker, NonFiniteInitialPoseFailsWithoutPropagatingNaN) {
  Pose T_nan = Pose::Identity();
  T_nan.translation().x() = std::nan("");
  const test::SphereAndWall scene = two_spheres();
  const PinholeIntrinsics K = intrinsics();
  CpuMapBackend map(map_config());
  const DepthImage depth = scene.render(K, Pose::Identity());
  map.allocate({&depth, nullptr, K, Pose::Identity()});
  map.integrate({&depth, nullptr, K, Pose::Identity()});
  RaycastResult model;
  map.raycast(K, Pose::Identity(), RaycastSettings{}, model);
  DepthPyramid pyramid;
  build_depth_pyramid(depth, K, 5, pyramid);
  CpuIcpBackend icp;
  IcpTracker tracker({}, icp);
  const TrackingResult r = tracker.track(pyramid, model, T_nan);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("not a valid pose"), std::string::npos) << r.failure;
}

TEST(IcpTracker, RobustKernelNamesRoundTrip) {
  for (RobustKernel k : {RobustKernel::kNone, RobustKernel::kHuber, RobustKernel::kTukey})
    EXPECT_EQ(parse_robust_kernel(robust_kernel_name(k)), k);
  EXPECT_THROW(parse_robust_kernel("cauchy"), Error);
}

TEST(IcpTracker, SettingsOutOfRangeAreRefusedByName) {
  EXPECT_NO_THROW(validate(IcpTrackerConfig{}));
  const auto refused = [](auto change, const std::string& name) {
    IcpTrackerConfig config;
    change(config);
    try {
      validate(config);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << name << " was accepted";
  };
  refused([](IcpTrackerConfig& c) { c.num_levels = 0; }, "num_levels");
  refused([](IcpTrackerConfig& c) { c.iterations = {4, -1}; }, "iterations");
  refused([](IcpTrackerConfig& c) { c.iteration_max_translation_m = 0; },
          "iteration_max_translation_m");
  refused([](IcpTrackerConfig& c) { c.frame_max_rotation_deg = NAN; }, "frame_max_rotation_deg");
  refused([](IcpTrackerConfig& c) { c.termination = -1e-3; }, "termination");
  refused([](IcpTrackerConfig& c) { c.rgb_weight = -1; }, "rgb_weight");
  refused([](IcpTrackerConfig& c) { c.rgb_levels = -1; }, "rgb_levels");
  refused([](IcpTrackerConfig& c) { c.rgb_first_level = -1; }, "rgb_first_level");
  refused([](IcpTrackerConfig& c) { c.rgb_channels = 2; }, "rgb_channels = 2");
  refused([](IcpTrackerConfig& c) { c.rgb_lm_initial_lambda = -1; }, "rgb_lm_initial_lambda");
  refused([](IcpTrackerConfig& c) { c.rgb_termination = -1; }, "rgb_termination");
  refused([](IcpTrackerConfig& c) { c.rgb_max_abs_residual = 0; }, "rgb_max_abs_residual");
  refused([](IcpTrackerConfig& c) { c.rgb_huber = -0.1f; }, "rgb_huber");
  refused([](IcpTrackerConfig& c) { c.rgb_min_gradient = NAN; }, "rgb_min_gradient");
}

TEST(IcpTracker, JointSystemAddsTheMeansOfBothTerms) {
  NormalEquations icp, rgb;
  icp.H = 4.0 * Eigen::Matrix<double, 6, 6>::Identity();
  icp.g.setConstant(2.0);
  icp.weighted_sq_residual = 8.0;
  icp.count = 4;
  rgb.H = 10.0 * Eigen::Matrix<double, 6, 6>::Identity();
  rgb.g.setConstant(-10.0);
  rgb.weighted_sq_residual = 30.0;
  rgb.count = 10;
  const NormalEquations joint = joint_equations(icp, rgb, 0.5);
  EXPECT_DOUBLE_EQ(joint.H(0, 0), 1.0 + 0.5 * 1.0);
  EXPECT_DOUBLE_EQ(joint.H(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(joint.g(3), 0.5 + 0.5 * -1.0);
  EXPECT_DOUBLE_EQ(joint.weighted_sq_residual, 2.0 + 0.5 * 3.0);
  EXPECT_EQ(joint.count, 4);  // ICP's matches, for the tracker's match-loss test
  // No photometric terms, or weight 0: ICP's mean system alone.
  const NormalEquations alone = joint_equations(icp, NormalEquations{}, 0.5);
  EXPECT_DOUBLE_EQ(alone.H(2, 2), 1.0);
  EXPECT_DOUBLE_EQ(joint_equations(icp, rgb, 0.0).weighted_sq_residual, 2.0);
}

TEST(IcpTracker, FrameOfAnotherSceneFailsTheQualityCheck) {
  const test::SphereAndWall scene = two_spheres();
  const PinholeIntrinsics K = intrinsics();
  CpuMapBackend map(map_config());
  const DepthImage model_depth = scene.render(K, Pose::Identity());
  map.allocate({&model_depth, nullptr, K, Pose::Identity()});
  map.integrate({&model_depth, nullptr, K, Pose::Identity()});
  RaycastResult model;
  map.raycast(K, Pose::Identity(), RaycastSettings{}, model);
  DepthImage far(K.width, K.height, 0.f);  // a wall 4 m away: nothing matches
  for (float& d : far.pixels()) d = 4.0f;
  DepthPyramid pyramid;
  build_depth_pyramid(far, K, 5, pyramid);
  CpuIcpBackend icp;
  IcpTracker tracker({}, icp);
  const TrackingResult r = tracker.track(pyramid, model, Pose::Identity());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("inlier ratio"), std::string::npos) << r.failure;
  EXPECT_LT(r.inlier_ratio, 0.15);
  EXPECT_TRUE(is_valid_pose(r.T_W_C));
}

TEST(IcpTracker, SolveDampedRejectsSingularSystems) {
  NormalEquations eq;  // all zero
  Vector6d xi;
  EXPECT_FALSE(solve_damped(eq, 0.0, false, xi));
  eq.H.setIdentity();
  eq.g.setOnes();
  ASSERT_TRUE(solve_damped(eq, 1.0, true, xi));
  EXPECT_DOUBLE_EQ(xi(0), 0.0);
  EXPECT_DOUBLE_EQ(xi(3), -0.5);
}

}  // namespace
}  // namespace kf
