#include "knobfusion/backend/photometric_equations.hpp"

#include <fmt/format.h>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

void check_photometric_level(const PhotometricLevelData& level) {
  const auto sized = [](const Image<float>* image, const PinholeIntrinsics& K) {
    return image != nullptr && image->width() == K.width && image->height() == K.height;
  };
  if (!sized(level.depth_m, level.K) || !sized(level.intensity, level.K) ||
      !sized(level.intensity_V, level.K_V) || !sized(level.grad_x_V, level.K_V) ||
      !sized(level.grad_y_V, level.K_V))
    throw Error(
        fmt::format("photometric level: the frame's images must be {}x{} and the reference's {}x{}",
                    level.K.width, level.K.height, level.K_V.width, level.K_V.height));
}

NormalEquations photometric_equations(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params) {
  check_photometric_level(level);
  const kf_pose T_W_C_kf = to_kf_pose(T_W_C), T_V_W_kf = to_kf_pose(level.T_W_V.inverse());
  const kf_intrinsics K = to_kf_intrinsics(level.K), K_V = to_kf_intrinsics(level.K_V);
  NormalEquations eq;
  for (int y = 0; y < level.K.height; ++y)
    for (int x = 0; x < level.K.width; ++x) {
      const float z = level.depth_m->at(x, y), intensity_C = level.intensity->at(x, y);
      if (!(z > 0) || !(intensity_C >= 0)) continue;
      float J[6], r;
      if (!kf_photometric_term(kf_backproject(K, static_cast<float>(x), static_cast<float>(y), z),
                               intensity_C, T_W_C_kf, T_V_W_kf, K_V, level.intensity_V->data(),
                               level.grad_x_V->data(), level.grad_y_V->data(), params, J, &r))
        continue;
      const Eigen::Matrix<double, 6, 1> Jd =
          Eigen::Map<const Eigen::Matrix<float, 6, 1>>(J).cast<double>();
      eq.H += Jd * Jd.transpose();
      eq.g += Jd * static_cast<double>(r);
      eq.weighted_sq_residual += static_cast<double>(r) * r;
      eq.sq_residual += static_cast<double>(r) * r;
      ++eq.count;
    }
  return eq;
}

}  // namespace kf
