#include <cmath>
#include <numbers>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/trajectories.hpp"

namespace kf::synth {

Trajectory slide_trajectory(std::size_t frames, const SlideOptions& o) {
  if (!(o.rate_hz > 0) || !(o.period_s > 0) || !(o.speed_m_s > 0) || !(o.x_max_m > 0))
    throw Error("slide_trajectory: rate, period, speed and x range must be positive");
  Trajectory trajectory;
  trajectory.reserve(frames);
  const double omega = 2.0 * std::numbers::pi / o.period_s;
  const double span_m = o.x_max_m - o.start_W.x();  // one way
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / o.rate_hz;
    // A triangle wave: out to +x_max, back to the start, and so on.
    const double s = std::fmod(o.speed_m_s * t, 2.0 * span_m);
    const double x = o.start_W.x() + (s <= span_m ? s : 2.0 * span_m - s);
    const Eigen::Vector3d eye_W(x, o.start_W.y(),
                                o.start_W.z() + o.height_amplitude_m * std::sin(omega * t));
    Pose T_W_C = look_at(eye_W, eye_W + Eigen::Vector3d::UnitY());
    const double roll_rad =
        o.roll_amplitude_deg * std::numbers::pi / 180.0 * std::sin(0.5 * omega * t);
    T_W_C.linear() = T_W_C.linear() * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ());
    trajectory.push_back({t, T_W_C});
  }
  return trajectory;
}

}  // namespace kf::synth
