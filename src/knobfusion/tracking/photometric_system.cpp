#include "knobfusion/tracking/photometric_system.hpp"

#include "knobfusion/backend/shared_conversions.hpp"

namespace kf {

NormalEquations photometric_equations(const DepthImage& depth_m, const IntensityImage& intensity,
                                      const PinholeIntrinsics& K, const Pose& T_W_C,
                                      const IntensityLevel& reference, const PinholeIntrinsics& K_V,
                                      const Pose& T_W_V, const kf_photometric_params& params) {
  const kf_pose T_W_C_kf = to_kf_pose(T_W_C), T_V_W_kf = to_kf_pose(T_W_V.inverse());
  const kf_intrinsics K_V_kf = to_kf_intrinsics(K_V);
  NormalEquations eq;
  for (int y = 0; y < depth_m.height(); ++y)
    for (int x = 0; x < depth_m.width(); ++x) {
      const float z = depth_m.at(x, y);
      if (!(z > 0)) continue;
      const Eigen::Vector3f p = K.backproject(static_cast<float>(x), static_cast<float>(y), z);
      float J[6], r;
      if (!kf_photometric_term({p.x(), p.y(), p.z()}, intensity.at(x, y), T_W_C_kf, T_V_W_kf,
                               K_V_kf, reference.intensity.data(), reference.grad_x.data(),
                               reference.grad_y.data(), params, J, &r))
        continue;
      const Eigen::Map<const Eigen::Matrix<float, 6, 1>> Jv(J);
      const Eigen::Matrix<double, 6, 1> Jd = Jv.cast<double>();
      eq.H += Jd * Jd.transpose();
      eq.g += Jd * static_cast<double>(r);
      eq.weighted_sq_residual += static_cast<double>(r) * r;
      eq.sq_residual += static_cast<double>(r) * r;
      ++eq.count;
    }
  return eq;
}

}  // namespace kf
