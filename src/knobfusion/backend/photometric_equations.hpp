#pragma once
// The photometric normal equations of one pyramid level, one term at a time in double over the
// frame's pixels in row order (shared/photometric.h's term per pixel with depth and selected
// intensity): the reference the CPU backend's lanes and the OpenCL kernel are checked against.
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

// Throws kf::Error when the level's images do not have their cameras' sizes.
void check_photometric_level(const PhotometricLevelData& level);

// Throws as check_photometric_level.
NormalEquations photometric_equations(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params);

}  // namespace kf
