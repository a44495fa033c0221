#pragma once
// The intensity images the photometric term (shared/photometric.h) reads, built once per frame:
// per level the intensity in [0, 1] (-1 where there is none) and its gradient per pixel, on the
// same levels as the depth pyramid.
#include <vector>

#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/core/image.hpp"

namespace kf {

using IntensityImage = Image<float>;

struct IntensityLevel {
  IntensityImage intensity;       // [0, 1]; -1: no intensity
  IntensityImage grad_x, grad_y;  // per pixel; 0 where a neighbour has no intensity
  // The intensity where this frame's own gradient is steep enough to carry a term when it is
  // the frame being aligned, -1 elsewhere: flat pixels are dropped once per frame instead of
  // being warped every iteration only to meet a flat reference.
  IntensityImage selected;
};

struct IntensityPyramid {
  std::vector<IntensityLevel> levels;  // [0] = finest
};

// Luma of 8-bit RGB (ITU-R BT.601: 0.299 R + 0.587 G + 0.114 B), scaled to [0, 1].
IntensityImage intensity_of(const ColorImage& color);

// What an intensity pyramid holds of the colour: its luma, or one of its channels (scaled to
// [0, 1]; the tracker's rgb_channels = 3 compares the three separately).
enum class ColorChannel { kLuma, kRed, kGreen, kBlue };

// Auto exposure changes a frame's brightness by up to 5 % from one frame to the next on TUM
// fr1 (measured in docs/tracking.md), as much as the texture's contrast at a pixel. This maps
// the valid pixels to mean kNormalizedMean and standard deviation kNormalizedSd (clamped to
// [0, 1]), the global gain and bias that consecutive views of one scene share.
inline constexpr double kNormalizedMean = 0.5, kNormalizedSd = 0.2;

// The affine map of valid intensities v -> out_mean + scale (v - in_mean), clamped to [0, 1]
// (identity by default).
struct ExposureMap {
  float in_mean = 0.0f, scale = 1.0f, out_mean = 0.0f;
};
void apply_exposure(const ExposureMap& map, IntensityImage& intensity);
// Normalises `intensity` and returns the map it applied (identity when it has fewer than two
// valid pixels or no contrast).
ExposureMap normalize_exposure(IntensityImage& intensity);

// Halves an intensity image: the mean of a 2x2 block, -1 unless all four have intensity.
IntensityImage downsample_intensity(const IntensityImage& intensity);

// Central differences (I(x+1) - I(x-1)) / 2 and likewise in y; 0 on the border and where a
// neighbour has no intensity.
void intensity_gradients(const IntensityImage& intensity, IntensityImage& grad_x,
                         IntensityImage& grad_y);

// Level 0 from `color` (exposure-normalized with `normalize`), then num_levels - 1 halvings,
// each with its gradients (their buffers reused when `out` already holds images of the right
// size).
// `selected` keeps the pixels of |gradient| >= select_min_gradient.
// Returns the exposure map level 0 was normalised with (identity without `normalize`).
ExposureMap build_intensity_pyramid(const ColorImage& color, int num_levels, IntensityPyramid& out,
                                    bool normalize = false, float select_min_gradient = 0.0f,
                                    ColorChannel channel = ColorChannel::kLuma);
// The same from the model's colour (RaycastResult::colors; -1 where it has none), level 0 mapped
// by `exposure`: the frame's own map, so that frame and model are compared on one scale. The
// model's colour averages many frames and covers only what the map holds, so normalising it over
// its own pixels would compare two different statistics.
void build_intensity_pyramid(const Image<Float4>& model_colors, int num_levels,
                             IntensityPyramid& out, const ExposureMap& exposure,
                             float select_min_gradient = 0.0f,
                             ColorChannel channel = ColorChannel::kLuma);

}  // namespace kf
