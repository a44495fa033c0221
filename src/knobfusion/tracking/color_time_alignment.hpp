#pragma once
// Colour resampled at its depth's instant (shared/color_time.h says why). The camera's motion
// over the few milliseconds between the two is the last frame-to-frame motion, as the motion
// prior's constant velocity (motion_model.hpp).
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf {

// The colour camera's pose at depth time + offset_s relative to the depth camera's at depth
// time, when the camera keeps the constant body velocity of its motion from T_W_prev to
// T_W_last over dt_s: pose_power(T_W_prev^-1 T_W_last, offset_s / dt_s); identity when dt_s is
// not positive.
Pose color_pose_in_depth_frame(const Pose& T_W_prev, const Pose& T_W_last, double dt_s,
                               double offset_s);

// Resamples `color` (captured from pose T_D_Cc relative to the depth camera, same size and
// intrinsics K as `depth`) at the depth's instant, bilinearly. A pixel without depth takes its
// point at the frame's mean depth (the shift then is that of a surface at the mean distance,
// which is right for rotation and keeps the image continuous); a point that leaves the colour
// image takes the nearest border pixel. Writes into `out`, resized to the depth's size.
void align_color_to_depth_time(const ColorImage& color, const DepthImage& depth,
                               const PinholeIntrinsics& K, const Pose& T_D_Cc, ColorImage& out);

}  // namespace kf
