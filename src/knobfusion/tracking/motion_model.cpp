#include "knobfusion/tracking/motion_model.hpp"

namespace kf {

Pose extrapolate_pose(const Pose& T_W_prev, const Pose& T_W_last, double alpha) {
  if (alpha == 0.0) return T_W_last;
  // The motion in the last camera's frame: T_prev_last, applied once more on the right.
  return orthonormalized(T_W_last * pose_power(T_W_prev.inverse() * T_W_last, alpha));
}

}  // namespace kf
