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
  // A row's terms summed in float (at most a few hundred), the rows in double.
  for (int y = y_begin; y < y_end; ++y) {
    float h[21] = {}, g[6] = {}, sq = 0;
    long count = 0;
    for (int x = 0; x < depth.width(); ++x) {
      const float z = depth.at(x, y), i_C = intensity.at(x, y);
      if (!(z > 0) || !(i_C >= 0)) continue;
      const Eigen::Vector3f p = level.K.backproject(static_cast<float>(x), static_cast<float>(y), z);
      float J[6], r;
      if (!kf_photometric_term({p.x(), p.y(), p.z()}, i_C, T_W_C_kf, T_V_W_kf, K_V,
                               level.intensity_V->data(), level.grad_x_V->data(),
                               level.grad_y_V->data(), params, J, &r))
        continue;
      for (int i = 0, k = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) h[k++] += J[i] * J[j];
        g[i] += J[i] * r;
      }
      sq += r * r;
      ++count;
    }
    for (int i = 0, k = 0; i < 6; ++i) {
      for (int j = 0; j <= i; ++j) eq.H(i, j) += h[k++];
      eq.g(i) += g[i];
    }
    eq.weighted_sq_residual += sq;
    eq.sq_residual += sq;
    eq.count += count;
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
