#pragma once
// Pixel-level conversions the readers apply: raw depth units to metres, vertical flip, and the
// paper's 2x downscale (640x480 -> 320x240).
#include <algorithm>

#include "knobfusion/core/image.hpp"
#include "knobfusion/io/image_io.hpp"

namespace kf {

// Metres from raw units; 0 and `no_reading` (when not 0) become 0, no reading.
DepthImage depth_from_raw(const Depth16Image& raw, float metres_per_unit,
                          std::uint16_t no_reading = 0);

// Depth-edge test of the 2x downscale. A 2x2 block whose valid readings span more than
// max(max_spread_m, max_spread_fraction * nearest reading) straddles a depth discontinuity;
// its mean would be a "flying pixel" between foreground and background that no surface
// contains, so the output is 0 (missing) instead. The relative term keeps far, noisy but
// continuous surfaces: Kinect v1 depth is quantised in disparity, so its step grows as z^2
// (about 1 cm at 2 m, 4-5 cm at 4 m).
struct DepthDownscaleOptions {
  float max_spread_m = 0.03f;
  float max_spread_fraction = 0.03f;
};

// Halves each dimension (an odd last row/column is dropped, as PinholeIntrinsics::downsampled
// does). Each output pixel is the mean of the valid (> 0) readings of its 2x2 block only, so
// missing pixels never pull depth towards 0 (InfiniTAM's filterSubsampleWithHoles does the
// same); a block without valid readings, or failing the edge test above, is 0. KinectFusion
// instead averages the readings within 3 sigma of the block's centre reading; rejecting the
// whole block is stricter at edges and symmetric (no reference-pixel choice).
DepthImage downscale_depth_2x(const DepthImage& depth_m, const DepthDownscaleOptions& options = {});

// Halves each dimension by rounding 2x2 block averages per channel.
ColorImage downscale_color_2x(const ColorImage& color);

// Reverses the row order (first row becomes last).
template <class T>
void flip_rows(Image<T>& image) {
  for (int top = 0, bottom = image.height() - 1; top < bottom; ++top, --bottom)
    std::swap_ranges(&image.at(0, top), &image.at(0, top) + image.width(), &image.at(0, bottom));
}

}  // namespace kf
