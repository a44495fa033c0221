#include "knobfusion/tracking/intensity_pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace kf {

namespace {

// The previous frame's buffer when it has the size already: fresh images every frame cost page
// faults (the pyramid is rebuilt per frame, in the track stage).
void ensure_size(IntensityImage& image, int width, int height) {
  if (image.width() != width || image.height() != height) image.resize(width, height);
}

// ITU-R BT.601 luma of 0-255 RGB, in [0, 1].
inline float luma(float r, float g, float b) {
  return (0.299f * r + 0.587f * g + 0.114f * b) / 255.0f;
}

// The channel of 0-255 RGB, in [0, 1].
inline float channel_of(ColorChannel channel, float r, float g, float b) {
  switch (channel) {
    case ColorChannel::kRed:
      return r / 255.0f;
    case ColorChannel::kGreen:
      return g / 255.0f;
    case ColorChannel::kBlue:
      return b / 255.0f;
    case ColorChannel::kLuma:
      break;
  }
  return luma(r, g, b);
}

void intensity_into(const ColorImage& color, IntensityImage& out,
                    ColorChannel channel = ColorChannel::kLuma) {
  ensure_size(out, color.width(), color.height());
  const Rgb8* in = color.data();
  float* o = out.data();
  if (channel == ColorChannel::kLuma) {  // the loop on its own: it vectorizes
    for (std::size_t i = 0; i < color.size(); ++i) o[i] = luma(in[i].r, in[i].g, in[i].b);
    return;
  }
  for (std::size_t i = 0; i < color.size(); ++i)
    o[i] = channel_of(channel, in[i].r, in[i].g, in[i].b);
}

void intensity_into(const Image<Float4>& colors, IntensityImage& out, ColorChannel channel) {
  ensure_size(out, colors.width(), colors.height());
  const Float4* in = colors.data();
  float* o = out.data();
  for (std::size_t i = 0; i < colors.size(); ++i)
    o[i] = in[i].w > 0 ? channel_of(channel, in[i].x, in[i].y, in[i].z) : -1.0f;
}

void downsample_into(const IntensityImage& intensity, IntensityImage& out) {
  ensure_size(out, intensity.width() / 2, intensity.height() / 2);
  for (int y = 0; y < out.height(); ++y) {
    const float* top = intensity.data() + static_cast<std::size_t>(2 * y) * intensity.width();
    const float* bottom = top + intensity.width();
    float* o = out.data() + static_cast<std::size_t>(y) * out.width();
    for (int x = 0; x < out.width(); ++x) {
      const float a = top[2 * x], b = top[2 * x + 1], c = bottom[2 * x], d = bottom[2 * x + 1];
      const bool hole = (a < 0) | (b < 0) | (c < 0) | (d < 0);
      o[x] = hole ? -1.0f : 0.25f * (a + b + c + d);
    }
  }
}

// `selected` = the intensity where |gradient| >= min_gradient_sq's root, -1 elsewhere.
void select_textured(const IntensityLevel& level, float min_gradient_sq, IntensityImage& selected) {
  ensure_size(selected, level.intensity.width(), level.intensity.height());
  const float *in = level.intensity.data(), *gx = level.grad_x.data(), *gy = level.grad_y.data();
  float* o = selected.data();
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const float v = in[i], sq = gx[i] * gx[i] + gy[i] * gy[i];  // loads first: vectorizes
    o[i] = sq < min_gradient_sq ? -1.0f : v;
  }
}

}  // namespace

IntensityImage intensity_of(const ColorImage& color) {
  IntensityImage out;
  intensity_into(color, out);
  return out;
}

void apply_exposure(const ExposureMap& map, IntensityImage& intensity) {
  // Branch-free, so that the loop vectorizes: holes (< 0) pass through unchanged.
  float* p = intensity.data();
  for (std::size_t i = 0; i < intensity.size(); ++i) {
    const float v = p[i], mapped = std::min(
                              std::max(map.out_mean + map.scale * (v - map.in_mean), 0.0f), 1.0f);
    p[i] = v >= 0 ? mapped : v;
  }
}

ExposureMap normalize_exposure(IntensityImage& intensity) {
  double sum = 0, sum_sq = 0;
  long n = 0;
  for (float v : intensity.pixels())
    if (v >= 0) sum += v, sum_sq += static_cast<double>(v) * v, ++n;
  if (n < 2) return {};
  const double mean = sum / n, sd = std::sqrt(std::max(sum_sq / n - mean * mean, 0.0));
  if (!(sd > 1e-6)) return {};
  const ExposureMap map{static_cast<float>(mean), static_cast<float>(kNormalizedSd / sd),
                        static_cast<float>(kNormalizedMean)};
  apply_exposure(map, intensity);
  return map;
}

IntensityImage downsample_intensity(const IntensityImage& intensity) {
  IntensityImage out;
  downsample_into(intensity, out);
  return out;
}

void intensity_gradients(const IntensityImage& intensity, IntensityImage& grad_x,
                         IntensityImage& grad_y) {
  const int w = intensity.width(), h = intensity.height();
  ensure_size(grad_x, w, h);
  ensure_size(grad_y, w, h);
  grad_x.fill(0.0f);
  grad_y.fill(0.0f);
  for (int y = 1; y < h - 1; ++y) {
    // Three images in, two out: __restrict tells the vectorizer they do not overlap.
    const float* __restrict row = intensity.data() + static_cast<std::size_t>(y) * w;
    const float* __restrict up = row - w, * __restrict down = row + w;
    float* __restrict gx = grad_x.data() + static_cast<std::size_t>(y) * w;
    float* __restrict gy = grad_y.data() + static_cast<std::size_t>(y) * w;
    for (int x = 1; x < w - 1; ++x) {
      const float l = row[x - 1], r = row[x + 1], u = up[x], d = down[x];
      const bool valid = (l >= 0) & (r >= 0) & (u >= 0) & (d >= 0);  // no branches: vectorizes
      gx[x] = valid ? 0.5f * (r - l) : 0.0f;
      gy[x] = valid ? 0.5f * (d - u) : 0.0f;
    }
  }
}

namespace {

// Builds levels 1.. (and every level's gradients and selection) once level 0's intensity is in.
void build_levels(int num_levels, IntensityPyramid& out, float select_min_gradient) {
  const float min_sq = select_min_gradient * select_min_gradient;
  for (int l = 0; l < num_levels; ++l) {
    IntensityLevel& level = out.levels[static_cast<std::size_t>(l)];
    if (l > 0)
      downsample_into(out.levels[static_cast<std::size_t>(l - 1)].intensity, level.intensity);
    intensity_gradients(level.intensity, level.grad_x, level.grad_y);
    select_textured(level, min_sq, level.selected);
  }
}

}  // namespace

ExposureMap build_intensity_pyramid(const ColorImage& color, int num_levels, IntensityPyramid& out,
                                    bool normalize, float select_min_gradient,
                                    ColorChannel channel) {
  out.levels.resize(static_cast<std::size_t>(std::max(num_levels, 0)));
  if (out.levels.empty()) return {};
  IntensityImage& level0 = out.levels[0].intensity;
  intensity_into(color, level0, channel);
  const ExposureMap exposure = normalize ? normalize_exposure(level0) : ExposureMap{};
  build_levels(num_levels, out, select_min_gradient);
  return exposure;
}

void build_intensity_pyramid(const Image<Float4>& model_colors, int num_levels,
                             IntensityPyramid& out, const ExposureMap& exposure,
                             float select_min_gradient, ColorChannel channel) {
  out.levels.resize(static_cast<std::size_t>(std::max(num_levels, 0)));
  if (out.levels.empty()) return;
  IntensityImage& level0 = out.levels[0].intensity;
  intensity_into(model_colors, level0, channel);
  apply_exposure(exposure, level0);
  build_levels(num_levels, out, select_min_gradient);
}

}  // namespace kf
