// Ground-truth trajectories: inside the room, clear of the objects, hand-held-like motion.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/renderer.hpp"
#include "knobfusion/synth/scene_library.hpp"
#include "knobfusion/synth/trajectories.hpp"

namespace kf::synth {
namespace {

using Eigen::Vector3d;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Named {
  std::string name;
  Trajectory trajectory;
};

std::vector<Named> default_trajectories(std::size_t frames) {
  std::vector<Named> out = {{"orbit", orbit_trajectory(frames)}};
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 42}) {
    out.push_back({"handheld seed " + std::to_string(seed), handheld_trajectory(frames, seed)});
  }
  return out;
}

TEST(Trajectories, StampedAt30HzWithRigidPoses) {
  for (const auto& [name, trajectory] : default_trajectories(90)) {
    ASSERT_EQ(trajectory.size(), 90u) << name;
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      EXPECT_NEAR(trajectory[i].timestamp_s, i / 30.0, 1e-12) << name;
      EXPECT_TRUE(is_valid_pose(trajectory[i].T_W_C, 1e-9)) << name;
    }
  }
  EXPECT_TRUE(orbit_trajectory(0).empty());
}

TEST(Trajectories, StayInsideTheRoomAndClearOfEverySurface) {
  const Scene scene = make_scene("room");
  for (const auto& [name, trajectory] : default_trajectories(900)) {  // 30 s each
    double closest = 1e9;
    for (const auto& stamped : trajectory) {
      const Vector3d eye = stamped.T_W_C.translation();
      ASSERT_TRUE(scene.room_W()->contains(eye)) << name;
      closest = std::min(closest, scene.sdf(eye));
    }
    EXPECT_GE(closest, 0.25) << name;
  }
}

TEST(Trajectories, PerFrameMotionIsLikeAHandHeldKinect) {
  for (const auto& [name, trajectory] : default_trajectories(900)) {
    double max_step_m = 0, max_step_deg = 0, total_m = 0;
    for (std::size_t i = 1; i < trajectory.size(); ++i) {
      const Pose delta = trajectory[i - 1].T_W_C.inverse() * trajectory[i].T_W_C;
      max_step_m = std::max(max_step_m, delta.translation().norm());
      max_step_deg = std::max(max_step_deg, rotation_angle_rad(delta) * kRadToDeg);
      total_m += delta.translation().norm();
    }
    EXPECT_LE(max_step_m, 0.025) << name;
    EXPECT_LE(max_step_deg, 2.0) << name;
    EXPECT_GE(total_m / (trajectory.size() - 1), 0.004) << name;  // it does move
  }
}

TEST(Trajectories, OrbitCirclesTheCentreLookingAtTheTarget) {
  const OrbitOptions options;
  const Trajectory trajectory = orbit_trajectory(360, options);
  for (const auto& stamped : trajectory) {
    const Vector3d eye = stamped.T_W_C.translation();
    EXPECT_NEAR((eye - options.center_W).head<2>().norm(), options.radius_m, 1e-9);
    EXPECT_LE(std::abs(eye.z() - options.center_W.z()), options.height_amplitude_m + 1e-12);
    const Vector3d target_C = stamped.T_W_C.inverse() * options.target_W;
    EXPECT_NEAR(target_C.x(), 0, 1e-9);
    EXPECT_NEAR(target_C.y(), 0, 1e-9);
    EXPECT_GT(target_C.z(), 0);
  }
  // 360 frames at the default 12 s period: back to the start.
  EXPECT_LT(
      (orbit_trajectory(361)[360].T_W_C.translation() - trajectory[0].T_W_C.translation()).norm(),
      1e-9);
}

TEST(Trajectories, HandheldIsDeterministicBySeed) {
  const Trajectory a = handheld_trajectory(100, 7), b = handheld_trajectory(100, 7);
  const Trajectory c = handheld_trajectory(100, 8);
  double differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].T_W_C.matrix(), b[i].T_W_C.matrix());
    differ = std::max(differ, (a[i].T_W_C.translation() - c[i].T_W_C.translation()).norm());
  }
  EXPECT_GT(differ, 0.1);
}

// The shake is what separates the hand-held path from its smooth version: a few mm and a few
// tenths of a degree, changing from frame to frame.
TEST(Trajectories, HandheldShakeIsAFewMillimetresAndTenthsOfADegree) {
  HandheldOptions steady;
  steady.shake_translation_m = 0;
  steady.shake_rotation_deg = 0;
  const Trajectory shaky = handheld_trajectory(300, 3),
                   smooth = handheld_trajectory(300, 3, steady);
  double max_m = 0, max_deg = 0, sum_m = 0;
  for (std::size_t i = 0; i < shaky.size(); ++i) {
    const Pose shake = smooth[i].T_W_C.inverse() * shaky[i].T_W_C;
    max_m = std::max(max_m, shake.translation().norm());
    max_deg = std::max(max_deg, rotation_angle_rad(shake) * kRadToDeg);
    sum_m += shake.translation().norm();
  }
  EXPECT_GT(max_m, 0.002);
  EXPECT_LT(max_m, 0.01);
  EXPECT_GT(max_deg, 0.1);
  EXPECT_LT(max_deg, 0.5);
  EXPECT_GT(sum_m / shaky.size(), 0.001);
}

TEST(Trajectories, SlideSeesOnlyTheWallScenesPanelAndMovesAlongIt) {
  const Scene wall = make_scene("wall");
  const Trajectory slide = slide_trajectory(360);  // there and back (12 s)
  const PinholeIntrinsics K{320, 240, 262.5f, 262.5f, 159.5f, 119.5f};
  double min_x = 1e9, max_x = -1e9;
  for (std::size_t i = 0; i < slide.size(); ++i) {
    const Pose& T_W_C = slide[i].T_W_C;
    min_x = std::min(min_x, T_W_C.translation().x());
    max_x = std::max(max_x, T_W_C.translation().x());
    EXPECT_NEAR(T_W_C.linear().col(2).dot(Vector3d::UnitY()), 1.0, 1e-8) << "looks at +y";
    if (i > 0) {
      const double step = (T_W_C.translation() - slide[i - 1].T_W_C.translation()).norm();
      EXPECT_LT(step, 0.0125) << i;  // 1 cm along x, a little up or down
    }
    if (i % 45 != 0) continue;
    // Every pixel sees the panel's face (y = 1.49), about 1 m away: one plane, nothing else.
    const RenderedFrame frame = render_frame(wall, K, T_W_C);
    for (int y = 0; y < K.height; y += 7)
      for (int x = 0; x < K.width; x += 7) {
        const float z = frame.depth_m.at(x, y);
        ASSERT_GT(z, 0.f);
        const Vector3d p_W =
            T_W_C * K.backproject(static_cast<float>(x), static_cast<float>(y), z).cast<double>();
        ASSERT_NEAR(p_W.y(), 1.49, 1e-5) << "frame " << i << " pixel " << x << "," << y;
      }
  }
  EXPECT_NEAR(min_x, -0.8, 1e-9);
  EXPECT_NEAR(max_x, 0.8, 0.011);
}

TEST(LookAt, BuildsAnOpenCvCameraAndRejectsDegenerateViews) {
  const Pose T_W_C = look_at({0, 0, 1}, {2, 0, 1});
  EXPECT_TRUE(T_W_C.linear().col(2).isApprox(Vector3d(1, 0, 0)));   // z_C forward
  EXPECT_TRUE(T_W_C.linear().col(1).isApprox(Vector3d(0, 0, -1)));  // y_C down
  EXPECT_TRUE(T_W_C.linear().col(0).isApprox(Vector3d(0, -1, 0)));  // x_C right
  EXPECT_TRUE(is_valid_pose(T_W_C, 1e-12));
  EXPECT_THROW(look_at({1, 1, 1}, {1, 1, 1}), Error);
  EXPECT_THROW(look_at({0, 0, 1}, {0, 0, 0}), Error);  // straight down, parallel to up
}

}  // namespace
}  // namespace kf::synth
