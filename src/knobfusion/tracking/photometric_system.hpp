#pragma once
// The photometric normal equations of one pyramid level, summed in plain C++ over the frame's
// pixels with depth and intensity (shared/photometric.h's term per pixel). The scalar
// reference the backends' reductions will be checked against.
#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/shared/photometric.h"
#include "knobfusion/tracking/intensity_pyramid.hpp"

namespace kf {

// The frame (depth, intensity, camera K) at estimate T_W_C against the reference view V
// (pose T_W_V, camera K_V, its intensity and gradients).
NormalEquations photometric_equations(const DepthImage& depth_m, const IntensityImage& intensity,
                                      const PinholeIntrinsics& K, const Pose& T_W_C,
                                      const IntensityLevel& reference, const PinholeIntrinsics& K_V,
                                      const Pose& T_W_V, const kf_photometric_params& params);

}  // namespace kf
