#pragma once
// Colour resampled at its depth's instant (shared/color_time.h says why). The camera's motion
// over the few milliseconds between the two is the last frame-to-frame motion, as the motion
// prior's constant velocity (motion_model.hpp).
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf {

// The camera's body velocity (a twist per second, se3_log's order) between two poses
// dt_s apart: T_W(t) = T_W_last * se3_exp(velocity * (t - t_last)) at constant velocity.
Vector6d body_velocity(const Pose& T_W_prev, const Pose& T_W_last, double dt_s);

// The colour camera's pose at depth time + offset_s relative to the depth camera's at depth
// time, at constant body velocity: T_D_Cc = se3_exp(velocity * offset_s).
Pose color_pose_in_depth_frame(const Vector6d& velocity, double offset_s);

// Resamples `color` (captured from pose T_D_Cc relative to the depth camera, same size and
// intrinsics K as `depth`) at the depth's instant, bilinearly. A pixel without depth takes its
// point at the frame's mean depth (the shift then is that of a surface at the mean distance,
// which is right for rotation and keeps the image continuous); a point that leaves the colour
// image takes the nearest border pixel. Writes into `out`, resized to the depth's size.
void align_color_to_depth_time(const ColorImage& color, const DepthImage& depth,
                               const PinholeIntrinsics& K, const Pose& T_D_Cc, ColorImage& out);

}  // namespace kf
