#include "knobfusion/tracking/intensity_pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace kf {

IntensityImage intensity_of(const ColorImage& color) {
  IntensityImage out(color.width(), color.height());
  for (std::size_t i = 0; i < color.size(); ++i) {
    const Rgb8 c = color[i];
    out[i] = (0.299f * c.r + 0.587f * c.g + 0.114f * c.b) / 255.0f;
  }
  return out;
}

void normalize_exposure(IntensityImage& intensity) {
  double sum = 0, sum_sq = 0;
  long n = 0;
  for (float v : intensity.pixels())
    if (v >= 0) sum += v, sum_sq += static_cast<double>(v) * v, ++n;
  if (n < 2) return;
  const double mean = sum / n, sd = std::sqrt(std::max(sum_sq / n - mean * mean, 0.0));
  if (!(sd > 1e-6)) return;
  const float scale = static_cast<float>(kNormalizedSd / sd);
  for (float& v : intensity.pixels())
    if (v >= 0)
      v = std::clamp(static_cast<float>(kNormalizedMean) + scale * (v - static_cast<float>(mean)),
                     0.0f, 1.0f);
}

IntensityImage downsample_intensity(const IntensityImage& intensity) {
  IntensityImage out(intensity.width() / 2, intensity.height() / 2);
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const float a = intensity.at(2 * x, 2 * y), b = intensity.at(2 * x + 1, 2 * y);
      const float c = intensity.at(2 * x, 2 * y + 1), d = intensity.at(2 * x + 1, 2 * y + 1);
      out.at(x, y) = a < 0 || b < 0 || c < 0 || d < 0 ? -1.0f : 0.25f * (a + b + c + d);
    }
  return out;
}

void intensity_gradients(const IntensityImage& intensity, IntensityImage& grad_x,
                         IntensityImage& grad_y) {
  const int w = intensity.width(), h = intensity.height();
  if (grad_x.width() != w || grad_x.height() != h) grad_x = IntensityImage(w, h);
  if (grad_y.width() != w || grad_y.height() != h) grad_y = IntensityImage(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float gx = 0, gy = 0;
      if (x > 0 && y > 0 && x < w - 1 && y < h - 1) {
        const float l = intensity.at(x - 1, y), r = intensity.at(x + 1, y);
        const float u = intensity.at(x, y - 1), d = intensity.at(x, y + 1);
        if (l >= 0 && r >= 0 && u >= 0 && d >= 0) gx = 0.5f * (r - l), gy = 0.5f * (d - u);
      }
      grad_x.at(x, y) = gx;
      grad_y.at(x, y) = gy;
    }
}

void build_intensity_pyramid(const ColorImage& color, int num_levels, IntensityPyramid& out,
                             bool normalize, float select_min_gradient) {
  out.levels.resize(static_cast<std::size_t>(num_levels));
  for (int l = 0; l < num_levels; ++l) {
    IntensityLevel& level = out.levels[static_cast<std::size_t>(l)];
    if (l == 0) {
      level.intensity = intensity_of(color);
      if (normalize) normalize_exposure(level.intensity);
    } else {
      level.intensity = downsample_intensity(out.levels[static_cast<std::size_t>(l - 1)].intensity);
    }
    intensity_gradients(level.intensity, level.grad_x, level.grad_y);
    const float min_sq = select_min_gradient * select_min_gradient;
    level.selected = level.intensity;
    for (std::size_t i = 0; i < level.selected.size(); ++i)
      if (level.grad_x[i] * level.grad_x[i] + level.grad_y[i] * level.grad_y[i] < min_sq)
        level.selected[i] = -1.0f;
  }
}

}  // namespace kf
