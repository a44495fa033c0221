#include <gtest/gtest.h>

#include "knobfusion/tracking/motion_model.hpp"

namespace kf {
namespace {

Pose pose(double tx, double ty, double tz, double rx, double ry, double rz) {
  Vector6d xi;
  xi << tx, ty, tz, rx, ry, rz;
  return se3_exp(xi);
}

// Translation (m) plus rotation (rad) of a^-1 b: 0 for equal poses.
double difference(const Pose& a, const Pose& b) {
  const Pose d = a.inverse() * b;
  return d.translation().norm() + rotation_angle_rad(d);
}

TEST(MotionModel, ZeroAlphaKeepsTheLastPose) {
  const Pose prev = pose(0.1, 0, 0, 0, 0.1, 0), last = pose(0.2, 0.05, 0, 0, 0.15, 0);
  EXPECT_LT(difference(extrapolate_pose(prev, last, 0.0), last), 1e-12);
}

TEST(MotionModel, ConstantVelocityRepeatsTheLastMotion) {
  const Pose prev = pose(0.3, -0.1, 1.0, 0.2, 0.1, -0.3);
  const Pose motion = pose(0.01, 0.02, -0.005, 0.01, -0.02, 0.015);  // in the camera frame
  const Pose last = prev * motion;
  const Pose predicted = extrapolate_pose(prev, last, 1.0);
  EXPECT_LT(difference(predicted, last * motion), 1e-9);
  EXPECT_TRUE(is_valid_pose(predicted));
}

TEST(MotionModel, HalfAlphaGoesHalfWay) {
  const Pose prev = Pose::Identity(), last = pose(0.02, 0, 0, 0, 0, 0);
  EXPECT_NEAR(extrapolate_pose(prev, last, 0.5).translation().x(), 0.03, 1e-12);
}

}  // namespace
}  // namespace kf
