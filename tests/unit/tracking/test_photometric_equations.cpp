// The photometric system alone recovers a small motion in front of a textured plane: the
// frame and the reference are rendered exactly from the texture, and Gauss-Newton on
// photometric_equations reaches the true pose; the CPU backend's parallel sums agree with it.
#include <gtest/gtest.h>

#include <cmath>

#include "knobfusion/backend/photometric_equations.hpp"
#include "knobfusion/tracking/intensity_pyramid.hpp"

namespace kf {
namespace {

// The plane z = 1 of the world, its intensity a smooth function of (X, Y).
float texture(double X, double Y) {
  return static_cast<float>(0.5 + 0.2 * std::sin(9.0 * X) * std::cos(7.0 * Y) + 0.1 * X);
}

// Renders depth and intensity of the plane from T_W_C.
void render(const PinholeIntrinsics& K, const Pose& T_W_C, DepthImage& depth,
            IntensityImage& intensity) {
  depth = DepthImage(K.width, K.height);
  intensity = IntensityImage(K.width, K.height, -1.0f);
  const Eigen::Vector3d c = T_W_C.translation();
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x) {
      const Eigen::Vector3d ray_C((x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d ray_W = T_W_C.linear() * ray_C;
      const double s = (1.0 - c.z()) / ray_W.z();  // c + s ray_W on z = 1
      if (!(s > 0)) continue;
      const Eigen::Vector3d p_W = c + s * ray_W;
      depth.at(x, y) = static_cast<float>(s);  // ray_C has z = 1: s is the camera-frame depth
      intensity.at(x, y) = texture(p_W.x(), p_W.y());
    }
}

TEST(PhotometricEquations, GaussNewtonRecoversASmallMotionOverATexturedPlane) {
  const PinholeIntrinsics K{160, 120, 130.f, 130.f, 79.5f, 59.5f};
  const Pose T_W_V = Pose::Identity();
  const Pose T_W_true =
      se3_exp((Vector6d() << 0.012, -0.008, 0.01, 0.006, -0.004, 0.008).finished());
  DepthImage depth_V, depth_C;
  IntensityLevel reference;
  IntensityImage intensity_C;
  render(K, T_W_V, depth_V, reference.intensity);
  intensity_gradients(reference.intensity, reference.grad_x, reference.grad_y);
  render(K, T_W_true, depth_C, intensity_C);

  Pose T = T_W_V;  // start at the reference pose: 1-2 cm and ~0.6 degrees off
  const kf_photometric_params params{0.3f, 0.0f, 0.0f};
  PhotometricLevelData level;
  level.depth_m = &depth_C;
  level.intensity = &intensity_C;
  level.K = K;
  level.intensity_V = &reference.intensity;
  level.grad_x_V = &reference.grad_x;
  level.grad_y_V = &reference.grad_y;
  level.K_V = K;
  level.T_W_V = T_W_V;
  double first_error = 0, last_error = 0;
  for (int it = 0; it < 30; ++it) {
    const NormalEquations eq = photometric_equations(level, T, params);
    ASSERT_GT(eq.count, 10000);
    if (it == 0) first_error = eq.sq_residual / eq.count;
    last_error = eq.sq_residual / eq.count;
    const Vector6d xi = eq.H.ldlt().solve(-eq.g);
    T = T * se3_exp(xi);
    if (xi.norm() < 1e-7) break;
  }
  EXPECT_LT(last_error, 1e-3 * first_error);
  EXPECT_LT((T.translation() - T_W_true.translation()).norm(), 1e-3);  // from ~18 mm to < 1 mm
  const Eigen::AngleAxisd rotation_error(T.linear().transpose() * T_W_true.linear());
  EXPECT_LT(rotation_error.angle(), 1e-3);
}

}  // namespace
}  // namespace kf
