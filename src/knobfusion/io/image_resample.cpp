#include "knobfusion/io/image_resample.hpp"

#include <algorithm>

namespace kf {

DepthImage depth_from_raw(const Depth16Image& raw, float metres_per_unit,
                          std::uint16_t no_reading) {
  DepthImage out(raw.width(), raw.height());
  for (std::size_t i = 0; i < raw.size(); ++i)
    out[i] = raw[i] == no_reading ? 0.0f : static_cast<float>(raw[i]) * metres_per_unit;
  return out;
}

DepthImage downscale_depth_2x(const DepthImage& depth_m, const DepthDownscaleOptions& options) {
  DepthImage out(depth_m.width() / 2, depth_m.height() / 2);
  for (int y = 0; y < out.height(); ++y) {
    const float* row0 = &depth_m.at(0, 2 * y);
    const float* row1 = &depth_m.at(0, 2 * y + 1);
    for (int x = 0; x < out.width(); ++x) {
      const float block[4] = {row0[2 * x], row0[2 * x + 1], row1[2 * x], row1[2 * x + 1]};
      float sum = 0, nearest = 0, farthest = 0;
      int valid = 0;
      for (float d : block) {
        if (!(d > 0)) continue;
        nearest = valid == 0 ? d : std::min(nearest, d);
        farthest = valid == 0 ? d : std::max(farthest, d);
        sum += d;
        ++valid;
      }
      if (valid == 0) continue;
      const float allowed_spread_m =
          std::max(options.max_spread_m, options.max_spread_fraction * nearest);
      if (farthest - nearest > allowed_spread_m) continue;  // straddles a depth edge
      out.at(x, y) = sum / static_cast<float>(valid);
    }
  }
  return out;
}

ColorImage downscale_color_2x(const ColorImage& color) {
  ColorImage out(color.width() / 2, color.height() / 2);
  auto average = [](int a, int b, int c, int d) {
    return static_cast<std::uint8_t>((a + b + c + d + 2) / 4);
  };
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      const Rgb8& a = color.at(2 * x, 2 * y);
      const Rgb8& b = color.at(2 * x + 1, 2 * y);
      const Rgb8& c = color.at(2 * x, 2 * y + 1);
      const Rgb8& d = color.at(2 * x + 1, 2 * y + 1);
      out.at(x, y) = {average(a.r, b.r, c.r, d.r), average(a.g, b.g, c.g, d.g),
                      average(a.b, b.b, c.b, d.b)};
    }
  }
  return out;
}

}  // namespace kf
