#include "knobfusion/tracking/color_time_alignment.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/shared/color_time.h"

namespace kf {

Vector6d body_velocity(const Pose& T_W_prev, const Pose& T_W_last, double dt_s) {
  if (!(dt_s > 0)) return Vector6d::Zero();
  return se3_log(T_W_prev.inverse() * T_W_last) / dt_s;
}

Pose color_pose_in_depth_frame(const Vector6d& velocity, double offset_s) {
  return se3_exp(velocity * offset_s);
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

// Bilinear colour at (u, v), clamped to the image.
Rgb8 sample_clamped(const ColorImage& image, float u, float v) {
  const float max_u = static_cast<float>(image.width() - 1);
  const float max_v = static_cast<float>(image.height() - 1);
  u = std::clamp(u, 0.f, max_u);
  v = std::clamp(v, 0.f, max_v);
  const int x0 = std::min(static_cast<int>(u), image.width() - 2);
  const int y0 = std::min(static_cast<int>(v), image.height() - 2);
  const float ax = u - static_cast<float>(x0), ay = v - static_cast<float>(y0);
  const Rgb8 a = image.at(x0, y0), b = image.at(x0 + 1, y0);
  const Rgb8 c = image.at(x0, y0 + 1), d = image.at(x0 + 1, y0 + 1);
  const auto mix = [&](std::uint8_t pa, std::uint8_t pb, std::uint8_t pc, std::uint8_t pd) {
    const float top = (1.f - ax) * static_cast<float>(pa) + ax * static_cast<float>(pb);
    const float bottom = (1.f - ax) * static_cast<float>(pc) + ax * static_cast<float>(pd);
    return static_cast<std::uint8_t>((1.f - ay) * top + ay * bottom + 0.5f);  // in [0, 255.5)
  };
  return {mix(a.r, b.r, c.r, d.r), mix(a.g, b.g, c.g, d.g), mix(a.b, b.b, c.b, d.b)};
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
  tbb::parallel_for(
      tbb::blocked_range<int>(0, depth.height()), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y)
          for (int x = 0; x < depth.width(); ++x) {
            const float d = depth.at(x, y);
            float u_c, v_c;
            if (kf_color_source_pixel(k, T_Cc_D, static_cast<float>(x), static_cast<float>(y),
                                      d > 0 ? d : fallback_m, &u_c, &v_c)) {
              out.at(x, y) = sample_clamped(color, u_c, v_c);
            } else {
              out.at(x, y) = color.at(x, y);
            }
          }
      });
}

}  // namespace kf
