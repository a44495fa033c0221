#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "knobfusion/core/error.hpp"
#include "knobfusion/tracking/color_time_alignment.hpp"

namespace kf {
namespace {

constexpr int kWidth = 80, kHeight = 60;
const PinholeIntrinsics kK{kWidth, kHeight, 60.f, 60.f, 39.5f, 29.5f};

// A fronto-parallel plane at z_m whose colour is linear in the world point's x and y (so that
// bilinear resampling is exact up to the 8-bit rounding).
Rgb8 plane_color(double x_m, double y_m) {
  const auto channel = [](double v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
  };
  return {channel(128 + 200 * x_m), channel(128 + 150 * y_m), channel(100 + 100 * x_m - 80 * y_m)};
}

// The plane seen from camera pose T_W_C (the world frame is the depth camera's).
ColorImage render_plane(const Pose& T_W_C, double z_m) {
  ColorImage image(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const Eigen::Vector3d ray_C((x - kK.cx) / kK.fx, (y - kK.cy) / kK.fy, 1.0);
      const Eigen::Vector3d o = T_W_C.translation(), d = T_W_C.linear() * ray_C;
      const Eigen::Vector3d p = o + d * ((z_m - o.z()) / d.z());
      image.at(x, y) = plane_color(p.x(), p.y());
    }
  return image;
}

int max_channel_difference(const ColorImage& a, const ColorImage& b, int margin) {
  int worst = 0;
  for (int y = margin; y < kHeight - margin; ++y)
    for (int x = margin; x < kWidth - margin; ++x) {
      const Rgb8 p = a.at(x, y), q = b.at(x, y);
      worst = std::max({worst, std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)});
    }
  return worst;
}

TEST(ColorTimeAlignment, TheColoursPoseMovesOnAlongTheLastMotion) {
  Vector6d twist;
  twist << 0.3, -0.1, 0.05, 0.2, -0.4, 0.1;  // per second
  const Pose T_W_prev = se3_exp((Vector6d() << 1, 2, 3, 0.1, 0.2, 0.3).finished());
  const Pose T_W_last = T_W_prev * se3_exp(twist * 0.033);
  // 15 ms after the depth (and before it) along the same motion, seen from the depth's pose.
  EXPECT_TRUE(color_pose_in_depth_frame(T_W_prev, T_W_last, 0.033, 0.015)
                  .isApprox(se3_exp(twist * 0.015), 1e-9));
  EXPECT_TRUE(color_pose_in_depth_frame(T_W_prev, T_W_last, 0.033, -0.015)
                  .isApprox(se3_exp(twist * -0.015), 1e-9));
  // No duration: no motion.
  EXPECT_TRUE(color_pose_in_depth_frame(T_W_prev, T_W_last, 0.0, 0.015).isApprox(Pose::Identity()));
}

TEST(ColorTimeAlignment, ResamplesAPlaneSeenFromTheColoursPoseAsTheDepthCameraSawIt) {
  const double z_m = 1.5;
  const DepthImage depth(kWidth, kHeight, static_cast<float>(z_m));
  const ColorImage at_depth_time = render_plane(Pose::Identity(), z_m);
  Pose T_D_Cc = Pose::Identity();
  T_D_Cc.translation() << 0.02, -0.01, 0.005;  // a few pixels of shift at 1.5 m
  T_D_Cc.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const ColorImage captured = render_plane(T_D_Cc, z_m);
  ASSERT_GT(max_channel_difference(captured, at_depth_time, 4), 4);  // the motion shows
  ColorImage aligned;
  align_color_to_depth_time(captured, depth, kK, T_D_Cc, aligned);
  ASSERT_EQ(aligned.width(), kWidth);
  EXPECT_LE(max_channel_difference(aligned, at_depth_time, 4), 1);
}

TEST(ColorTimeAlignment, PixelsWithoutDepthMoveAsASurfaceAtTheMeanDepth) {
  const double z_m = 1.2;
  DepthImage depth(kWidth, kHeight, static_cast<float>(z_m));
  for (int y = 10; y < 30; ++y)
    for (int x = 20; x < 50; ++x) depth.at(x, y) = 0.f;  // a hole in the depth
  Pose T_D_Cc = Pose::Identity();
  T_D_Cc.translation() << -0.015, 0.01, 0.0;
  ColorImage aligned;
  align_color_to_depth_time(render_plane(T_D_Cc, z_m), depth, kK, T_D_Cc, aligned);
  EXPECT_LE(max_channel_difference(aligned, render_plane(Pose::Identity(), z_m), 4), 1);
}

TEST(ColorTimeAlignment, NoMotionLeavesTheColourAsCapturedAndSizesAreChecked) {
  const DepthImage depth(kWidth, kHeight, 2.f);
  const ColorImage captured = render_plane(Pose::Identity(), 2.0);
  ColorImage aligned;
  align_color_to_depth_time(captured, depth, kK, Pose::Identity(), aligned);
  EXPECT_EQ(max_channel_difference(aligned, captured, 0), 0);
  const ColorImage other_size(kWidth / 2, kHeight / 2);
  EXPECT_THROW(align_color_to_depth_time(other_size, depth, kK, Pose::Identity(), aligned), Error);
}

}  // namespace
}  // namespace kf
