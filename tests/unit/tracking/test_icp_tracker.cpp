#include <gtest/gtest.h>

#include "analytic_depth.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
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
  EXPECT_FALSE(r.failure.empty());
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
