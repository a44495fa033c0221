#pragma once
// The photometric normal equations of one pyramid level summed in plain C++ over the frame's
// pixels with depth and intensity (shared/photometric.h's term per pixel): the CPU backend sums
// row ranges of it in parallel; the whole image in row order is the reference the OpenCL
// kernel is checked against.
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

// Adds the terms of rows [y_begin, y_end) of the frame at estimate T_W_C into eq.
void add_photometric_rows(const PhotometricLevelData& level, const Pose& T_W_C,
                          const kf_photometric_params& params, int y_begin, int y_end,
                          NormalEquations& eq);

// All rows, in order.
NormalEquations photometric_equations(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params);

}  // namespace kf
