#include "knobfusion/tracking/motion_model.hpp"

namespace kf {

Pose extrapolate_pose(const Pose& T_W_prev, const Pose& T_W_last, double alpha) {
  if (alpha == 0.0) return T_W_last;
  // The motion in the last camera's frame: T_prev_last, applied once more on the right.
  const Vector6d xi = se3_log(T_W_prev.inverse() * T_W_last);
  return orthonormalized(T_W_last * se3_exp(alpha * xi));
}

}  // namespace kf
