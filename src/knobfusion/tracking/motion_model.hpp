#pragma once
// The initial estimate of frame-to-model tracking. InfiniTAM starts ICP at the last pose; a
// constant-velocity prior (as in DVO SLAM and ORB-SLAM) starts it at the last pose moved on by
// the last frame-to-frame motion, which for a hand-held camera at 30 Hz is most of the way.
#include "knobfusion/core/pose.hpp"

namespace kf {

// T_W_last * (T_W_prev^-1 T_W_last)^alpha, the power taken in the Lie algebra (se3_log/exp):
// alpha = 0 is the last pose, 1 constant velocity, in between a damped velocity.
Pose extrapolate_pose(const Pose& T_W_prev, const Pose& T_W_last, double alpha);

}  // namespace kf
