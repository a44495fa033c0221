#include "knobfusion/tracking/color_time_alignment.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/shared/color_time.h"

namespace kf {

Pose color_pose_in_depth_frame(const Pose& T_W_prev, const Pose& T_W_last, double dt_s,
                               double offset_s) {
  if (!(dt_s > 0)) return Pose::Identity();
  return pose_power(T_W_prev.inverse() * T_W_last, offset_s / dt_s);
}

namespace {

double mean_depth_m(const DepthImage& depth) {
  double sum = 0;
  long n = 0;
  for (float d : depth.pixels())
    if (d > 0) {
      sum += d;
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) : 1.0;
}

// Bilinear colour at (u, v), clamped to the image; the weights in 8-bit fixed point (the
// result is 8-bit too, and integer arithmetic keeps the per-pixel cost low).
Rgb8 sample_clamped(const ColorImage& image, float u, float v) {
  u = std::clamp(u, 0.f, static_cast<float>(image.width() - 1));
  v = std::clamp(v, 0.f, static_cast<float>(image.height() - 1));
  const int x0 = std::min(static_cast<int>(u), image.width() - 2);
  const int y0 = std::min(static_cast<int>(v), image.height() - 2);
  const int wx = static_cast<int>((u - static_cast<float>(x0)) * 256.f + 0.5f);
  const int wy = static_cast<int>((v - static_cast<float>(y0)) * 256.f + 0.5f);
  const Rgb8* top = &image.at(x0, y0);
  const Rgb8* bottom = top + image.width();
  const auto mix = [&](int a, int b, int c, int d) {
    const int upper = a * (256 - wx) + b * wx, lower = c * (256 - wx) + d * wx;
    return static_cast<std::uint8_t>((upper * (256 - wy) + lower * wy + 32768) >> 16);
  };
  return {mix(top[0].r, top[1].r, bottom[0].r, bottom[1].r),
          mix(top[0].g, top[1].g, bottom[0].g, bottom[1].g),
          mix(top[0].b, top[1].b, bottom[0].b, bottom[1].b)};
}

}  // namespace

void align_color_to_depth_time(const ColorImage& color, const DepthImage& depth,
                               const PinholeIntrinsics& K, const Pose& T_D_Cc, ColorImage& out) {
  if (color.width() != depth.width() || color.height() != depth.height() || color.width() < 2 ||
      color.height() < 2)
    throw Error("colour time alignment needs a colour image of the depth's size (at least 2x2)");
  if (out.width() != depth.width() || out.height() != depth.height())
    out.resize(depth.width(), depth.height());
  const kf_intrinsics k = to_kf_intrinsics(K);
  const kf_pose T_Cc_D = to_kf_pose(T_D_Cc.inverse());
  const float fallback_m = static_cast<float>(mean_depth_m(depth));
  std::vector<float> ray_x(static_cast<std::size_t>(depth.width()));
  for (int x = 0; x < depth.width(); ++x) ray_x[x] = (static_cast<float>(x) - k.cx) / k.fx;
  tbb::parallel_for(tbb::blocked_range<int>(0, depth.height()),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int y = rows.begin(); y != rows.end(); ++y) {
                        const float ray_y = (static_cast<float>(y) - k.cy) / k.fy;
                        for (int x = 0; x < depth.width(); ++x) {
                          const float d = depth.at(x, y);
                          float u_c, v_c;
                          if (kf_color_source_pixel(k, T_Cc_D, ray_x[x], ray_y,
                                                    d > 0 ? d : fallback_m, &u_c, &v_c)) {
                            out.at(x, y) = sample_clamped(color, u_c, v_c);
                          } else {
                            out.at(x, y) = color.at(x, y);
                          }
                        }
                      }
                    });
}

}  // namespace kf
