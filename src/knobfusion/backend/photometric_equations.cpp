#include "knobfusion/backend/photometric_equations.hpp"

#include <fmt/format.h>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

void check_sizes(const PhotometricLevelData& level) {
  const auto same = [](const Image<float>* image, const PinholeIntrinsics& K) {
    return image != nullptr && image->width() == K.width && image->height() == K.height;
  };
  if (level.depth_m == nullptr || level.depth_m->width() != level.K.width ||
      level.depth_m->height() != level.K.height || !same(level.intensity, level.K) ||
      !same(level.intensity_V, level.K_V) || !same(level.grad_x_V, level.K_V) ||
      !same(level.grad_y_V, level.K_V))
    throw Error(fmt::format(
        "photometric level: the frame's images must be {}x{} and the reference's {}x{}",
        level.K.width, level.K.height, level.K_V.width, level.K_V.height));
}

}  // namespace

void add_photometric_rows(const PhotometricLevelData& level, const Pose& T_W_C,
                          const kf_photometric_params& params, int y_begin, int y_end,
                          NormalEquations& eq) {
  check_sizes(level);
  const kf_pose T_W_C_kf = to_kf_pose(T_W_C), T_V_W_kf = to_kf_pose(level.T_W_V.inverse());
  const kf_intrinsics K_V = to_kf_intrinsics(level.K_V);
  const DepthImage& depth = *level.depth_m;
  const Image<float>& intensity = *level.intensity;
  for (int y = y_begin; y < y_end; ++y)
    for (int x = 0; x < depth.width(); ++x) {
      const float z = depth.at(x, y);
      if (!(z > 0)) continue;
      const Eigen::Vector3f p = level.K.backproject(static_cast<float>(x), static_cast<float>(y), z);
      float J[6], r;
      if (!kf_photometric_term({p.x(), p.y(), p.z()}, intensity.at(x, y), T_W_C_kf, T_V_W_kf,
                               K_V, level.intensity_V->data(), level.grad_x_V->data(),
                               level.grad_y_V->data(), params, J, &r))
        continue;
      const Eigen::Matrix<double, 6, 1> Jd =
          Eigen::Map<const Eigen::Matrix<float, 6, 1>>(J).cast<double>();
      eq.H.selfadjointView<Eigen::Lower>().rankUpdate(Jd);
      eq.g += Jd * static_cast<double>(r);
      eq.weighted_sq_residual += static_cast<double>(r) * r;
      eq.sq_residual += static_cast<double>(r) * r;
      ++eq.count;
    }
}

NormalEquations photometric_equations(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params) {
  NormalEquations eq;
  add_photometric_rows(level, T_W_C, params, 0, level.depth_m->height(), eq);
  complete_symmetric(eq);
  return eq;
}

}  // namespace kf
