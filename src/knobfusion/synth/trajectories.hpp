#pragma once
// Ground-truth camera trajectories (T_W_C, OpenCV camera axes) stamped at rate_hz from t = 0,
// sized for the built-in room (scene_library.hpp): the camera stays >= 0.25 m from every
// surface, looks at the table in the middle, and moves like a hand-held Kinect (<= ~2 cm and
// ~1-2 deg per frame at 30 Hz).
#include <cstddef>
#include <cstdint>

#include "knobfusion/core/pose.hpp"

namespace kf::synth {

// The camera at eye_W looking at target_W with image "up" (-y_C) as close to up_W as possible.
// Throws kf::Error when eye and target coincide or the view is parallel to up_W.
Pose look_at(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W,
             const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ());

// A circle around center_W (in its horizontal plane), the height going up and down twice per
// revolution, always looking at target_W. Defaults: r = 1 m at 1.3 m height +- 0.15 m, one
// revolution per 12 s = 360 frames: 1.8 cm and 1.0 deg per frame.
struct OrbitOptions {
  Eigen::Vector3d center_W{0.0, 0.0, 1.3};
  double radius_m = 1.0;
  double height_amplitude_m = 0.15;
  Eigen::Vector3d target_W{0.0, 0.0, 0.7};
  double period_s = 12.0;
  double start_angle_rad = 0.0;
  double rate_hz = 30.0;
};
Trajectory orbit_trajectory(std::size_t frames, const OrbitOptions& options = {});

// Sideways along the "wall" scene's panel (scene_library.hpp): the camera 1 m in front of it,
// looking straight at it, moves along x at speed_m_s (1 cm per frame at 30 Hz) between -x_max_m
// and +x_max_m and back, bobbing up and down by height_amplitude_m and turning about its view
// axis by roll_amplitude_deg (the three motions a plane leaves to the photometric term).
struct SlideOptions {
  Eigen::Vector3d start_W{-0.8, 0.5, 1.25};
  double x_max_m = 0.8;
  double speed_m_s = 0.3;
  double height_amplitude_m = 0.05;
  double roll_amplitude_deg = 3.0;
  double period_s = 4.0;  // of the bobbing and the roll
  double rate_hz = 30.0;
};
Trajectory slide_trajectory(std::size_t frames, const SlideOptions& options = {});

// A hand-held sweep: the camera drifts around center_W along a wobbling ellipse (azimuth,
// radius, height and look-at target each a mean motion plus three seeded sinusoids of 0.03-0.15
// Hz), plus a shake of three 3-6 Hz sinusoids per camera axis (a few mm, ~0.2 deg). Amplitudes
// are peaks: each wobble's sinusoids sum to at most the given value. The seed picks amplitudes,
// frequencies, phases and the sweep direction; the same seed gives the same trajectory.
struct HandheldOptions {
  Eigen::Vector3d center_W{0.0, 0.0, 1.3};
  double radius_x_m = 1.1;
  double radius_y_m = 0.85;
  double radius_wobble_m = 0.08;
  double height_wobble_m = 0.15;
  double angular_speed_rad_s = 0.3;  // mean azimuth rate
  double angular_wobble_rad = 0.25;  // amplitude of the azimuth's sinusoids
  Eigen::Vector3d target_W{0.0, 0.0, 0.75};
  double target_wobble_m = 0.12;
  double shake_translation_m = 0.004;  // per camera axis
  double shake_rotation_deg = 0.25;    // about each camera axis
  double rate_hz = 30.0;
};
Trajectory handheld_trajectory(std::size_t frames, std::uint64_t seed,
                               const HandheldOptions& options = {});

}  // namespace kf::synth
