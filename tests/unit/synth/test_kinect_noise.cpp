// Statistics of the Kinect noise model against its published constants.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <set>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/kinect_noise.hpp"
#include "knobfusion/synth/synthetic_options.hpp"

namespace kf::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const PinholeIntrinsics kK = default_synthetic_intrinsics();

Eigen::Vector3f pixel_ray(int u, int v) {
  return Eigen::Vector3f((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1).normalized();
}

// A surface at constant depth whose normal meets every pixel's ray at incidence_deg.
RenderedFrame constant_depth(float z_m, double incidence_deg) {
  RenderedFrame frame;
  frame.depth_m = DepthImage(kK.width, kK.height, z_m);
  frame.normals_C = NormalImage(kK.width, kK.height, Eigen::Vector3f::Zero());
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      const Eigen::Vector3f ray = pixel_ray(u, v);
      const Eigen::Vector3f axis = ray.cross(Eigen::Vector3f::UnitX()).normalized();
      const Eigen::Vector3f to_camera = -ray;
      frame.normals_C->at(u, v) =
          Eigen::AngleAxisf(static_cast<float>(incidence_deg * kDeg), axis) * to_camera;
    }
  }
  return frame;
}

struct Stats {
  double mean = 0, std = 0, missing = 0;
};

Stats error_stats(const DepthImage& noisy, float z_true) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (float z : noisy.pixels()) {
    if (z == 0) continue;
    sum += z - z_true;
    sum2 += (z - z_true) * (z - z_true);
    ++n;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(sum2 / n - mean * mean), 1.0 - double(n) / noisy.size()};
}

// Nguyen, Izadi & Lovell 2012 facing the surface: 0.0012 + 0.0019 (z - 0.4)^2.
TEST(KinectNoise, AxialStdMatchesNguyenAt1mAnd3m) {
  const KinectNoiseModel model;
  for (const double z : {1.0, 3.0}) {
    const double sigma_paper = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(kinect_axial_sigma_m(model, z, 0), sigma_paper, 1e-15);
    const Stats s =
        error_stats(apply_kinect_noise(constant_depth(z, 0), kK, model, 11), static_cast<float>(z));
    EXPECT_NEAR(s.std, sigma_paper, 0.1 * sigma_paper) << "z = " << z;
    EXPECT_LT(std::abs(s.mean), 0.25 * sigma_paper) << "z = " << z;
    EXPECT_LT(s.missing, 0.01);
  }
}

// Khoshelham & Elberink 2012: z = f b / d with d in 1/8 px, f = 585 px, b = 0.075 m.
TEST(KinectNoise, DepthIsQuantisedInDisparity) {
  const KinectNoiseModel model;
  const double fb = 585.0 * 0.075;
  EXPECT_NEAR(kinect_depth_step_m(model, 1.0), 1.0 / (8 * fb), 1e-12);   // 2.85 mm
  EXPECT_NEAR(kinect_depth_step_m(model, 5.0), 25.0 / (8 * fb), 1e-12);  // 7.1 cm
  const DepthImage noisy = apply_kinect_noise(constant_depth(2.0f, 0), kK, model, 5);
  std::set<float> levels;
  for (float z : noisy.pixels()) {
    if (z == 0) continue;
    const double disparity_eighths = 8 * fb / z;
    ASSERT_NEAR(disparity_eighths, std::round(disparity_eighths), 2e-4) << z;
    levels.insert(z);
  }
  ASSERT_GE(levels.size(), 5u);
  // Adjacent levels near 2 m are one step (~1.1 cm) apart: no values in between.
  for (auto it = std::next(levels.begin()); it != levels.end(); ++it) {
    const double mid = 0.5 * (*it + *std::prev(it));
    EXPECT_NEAR(*it - *std::prev(it), kinect_depth_step_m(model, mid), 0.05 * 0.0114);
  }
}

TEST(KinectNoise, MissingFractionGrowsAtGrazingIncidence) {
  const KinectNoiseModel model;
  std::vector<double> missing;
  for (const double angle : {0.0, 60.0, 74.0, 77.0, 80.0, 83.0, 86.0, 89.0}) {
    missing.push_back(
        error_stats(apply_kinect_noise(constant_depth(1.5f, angle), kK, model, 3), 1.5f).missing);
  }
  EXPECT_LT(missing[0], 0.01);
  EXPECT_LT(missing[1], 0.01);
  EXPECT_LT(missing[2], 0.01);
  for (std::size_t i = 3; i < missing.size(); ++i) {
    // Strictly up the 75-85 deg ramp, all gone beyond it.
    if (i <= 5) {
      EXPECT_GT(missing[i], missing[i - 1]);
    }
    EXPECT_GE(missing[i], missing[i - 1]);
  }
  EXPECT_NEAR(missing[4], 0.5, 0.05);  // 80 deg: half way up the 75-85 deg ramp
  EXPECT_GT(missing.back(), 0.999);
}

TEST(KinectNoise, ReadingsExistOnlyWithinTheRange) {
  const KinectNoiseModel model;
  EXPECT_EQ(error_stats(apply_kinect_noise(constant_depth(0.35f, 0), kK, model, 1), 0.35f).missing,
            1.0);
  EXPECT_EQ(error_stats(apply_kinect_noise(constant_depth(5.2f, 0), kK, model, 1), 5.2f).missing,
            1.0);
  EXPECT_LT(error_stats(apply_kinect_noise(constant_depth(0.5f, 0), kK, model, 1), 0.5f).missing,
            0.01);
}

// A step edge (1 m left, 2 m right): readings vanish next to it, about half of them.
TEST(KinectNoise, ReadingsGoMissingAtDepthDiscontinuities) {
  KinectNoiseModel model;
  model.lateral = false;
  RenderedFrame frame = constant_depth(1.0f, 0);
  for (int v = 0; v < kK.height; ++v) {
    for (int u = kK.width / 2; u < kK.width; ++u) frame.depth_m.at(u, v) = 2.0f;
  }
  const DepthImage noisy = apply_kinect_noise(frame, kK, model, 9);
  auto missing_in_column = [&](int u) {
    int missing = 0;
    for (int v = 0; v < kK.height; ++v) missing += noisy.at(u, v) == 0;
    return double(missing) / kK.height;
  };
  EXPECT_NEAR(missing_in_column(kK.width / 2 - 1), 0.5, 0.12);
  EXPECT_NEAR(missing_in_column(kK.width / 2), 0.5, 0.12);
  EXPECT_LT(missing_in_column(kK.width / 2 - 3), 0.02);
  EXPECT_LT(missing_in_column(kK.width / 2 + 2), 0.02);
}

// Lateral noise (sigma 0.8 px at 640 x 480 = 0.36 px here) moves edges by a pixel now and then.
TEST(KinectNoise, LateralNoiseMakesEdgesRagged) {
  KinectNoiseModel model;
  model.edge_dropout = model.axial = model.quantize = false;
  RenderedFrame frame = constant_depth(1.0f, 0);
  for (int v = 0; v < kK.height; ++v) {
    for (int u = kK.width / 2; u < kK.width; ++u) frame.depth_m.at(u, v) = 2.0f;
  }
  const DepthImage noisy = apply_kinect_noise(frame, kK, model, 9);
  int swapped_near = 0, swapped_far = 0;
  for (int v = 0; v < kK.height; ++v) {
    swapped_near += noisy.at(kK.width / 2 - 1, v) == 2.0f;  // P(N(0, 0.36) > 0.5) ~ 8%
    swapped_far += noisy.at(kK.width / 2 - 4, v) == 2.0f;
  }
  EXPECT_GT(swapped_near, 0.03 * kK.height);
  EXPECT_LT(swapped_near, 0.15 * kK.height);
  EXPECT_EQ(swapped_far, 0);
}

TEST(KinectNoise, ShadowedPixelsReadZero) {
  RenderedFrame frame = constant_depth(1.0f, 0);
  frame.shadowed = GrayImage(kK.width, kK.height, 0);
  for (int v = 0; v < kK.height; ++v) frame.shadowed->at(10, v) = 1;
  KinectNoiseModel model;
  model.lateral = false;
  const DepthImage noisy = apply_kinect_noise(frame, kK, model, 2);
  for (int v = 0; v < kK.height; ++v) {
    EXPECT_EQ(noisy.at(10, v), 0.0f);
    EXPECT_GT(noisy.at(12, v), 0.0f);
  }
}

TEST(KinectNoise, DeterministicBySeedWhateverTheThreadCount) {
  const KinectNoiseModel model;
  const RenderedFrame frame = constant_depth(2.0f, 30);
  const DepthImage a = apply_kinect_noise(frame, kK, model, 77);
  DepthImage single;
  tbb::task_arena(1).execute([&] { single = apply_kinect_noise(frame, kK, model, 77); });
  EXPECT_EQ(a.pixels(), single.pixels());
  EXPECT_NE(a.pixels(), apply_kinect_noise(frame, kK, model, 78).pixels());
}

TEST(KinectNoise, NeedsNormals) {
  RenderedFrame frame;
  frame.depth_m = DepthImage(4, 4, 1.0f);
  EXPECT_THROW(apply_kinect_noise(frame, kK, KinectNoiseModel{}, 1), Error);
}

}  // namespace
}  // namespace kf::synth
