#include "knobfusion/synth/synthetic_sequence.hpp"

#include <fmt/format.h>

#include <cmath>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/random.hpp"
#include "knobfusion/synth/scene_library.hpp"
#include "knobfusion/synth/trajectories.hpp"

namespace kf::synth {

namespace {
Trajectory make_trajectory(const SyntheticOptions& o) {
  switch (o.trajectory) {
    case TrajectoryKind::kOrbit:
      return orbit_trajectory(o.frames);
    case TrajectoryKind::kSlide:
      return slide_trajectory(o.frames);
    case TrajectoryKind::kHandheld:
      break;
  }
  return handheld_trajectory(o.frames, o.seed);
}
// The camera `offset_s` after frame `index` (before it when negative): along the motion to the
// neighbouring frame in that direction (se3 interpolation), held at the trajectory's ends.
Pose pose_after(const Trajectory& trajectory, std::size_t index, double offset_s) {
  const std::size_t other = offset_s > 0 ? index + 1 : index - 1;
  if (offset_s == 0 || (offset_s < 0 && index == 0) || other >= trajectory.size())
    return trajectory[index].T_W_C;
  const Pose& from = trajectory[index].T_W_C;
  const double dt_s = std::abs(trajectory[other].timestamp_s - trajectory[index].timestamp_s);
  const double s = dt_s > 0 ? std::abs(offset_s) / dt_s : 0.0;
  return from * pose_power(from.inverse() * trajectory[other].T_W_C, s);
}
}  // namespace

SyntheticSequence::SyntheticSequence(SyntheticOptions options)
    : options_(std::move(options)),
      scene_(make_scene(options_.scene)),
      trajectory_(make_trajectory(options_)) {
  if (!options_.intrinsics.valid()) {
    throw Error("synthetic sequence: invalid intrinsics " + options_.intrinsics.to_string());
  }
}

void SyntheticSequence::check_index(std::size_t index) const {
  if (index >= size()) {
    throw InputError(
        name(), fmt::format("frame {} out of range (the sequence has {} frames)", index, size()));
  }
}

std::uint64_t SyntheticSequence::frame_noise_seed(std::size_t index) const {
  return mix64(options_.seed, index);
}

RgbdFrame SyntheticSequence::load(std::size_t index) const {
  check_index(index);
  RenderOptions render;
  render.with_color = options_.with_color;
  if (options_.noise) {
    render.noise = noise_model_;
    render.noise_seed = frame_noise_seed(index);
  }
  // A jittered colour is rendered on its own, from the camera at its own instant.
  const double jitter_s = options_.color_jitter_ms / 1000.0 * (index % 2 == 0 ? 1.0 : -1.0);
  const bool color_apart = options_.with_color && jitter_s != 0;
  if (color_apart) render.with_color = false;
  RenderedFrame rendered =
      render_frame(scene_, options_.intrinsics, trajectory_[index].T_W_C, render);
  RgbdFrame frame;
  frame.index = index;
  frame.timestamp_s = trajectory_[index].timestamp_s;
  frame.depth_m = std::move(rendered.depth_m);
  frame.color = std::move(rendered.color);
  if (color_apart) {
    RenderOptions color_only;
    color_only.with_color = true;
    frame.color = std::move(render_frame(scene_, options_.intrinsics,
                                         pose_after(trajectory_, index, jitter_s), color_only)
                                .color);
    frame.color_timestamp_s = frame.timestamp_s + jitter_s;
  }
  frame.source = fmt::format("{}#{}", name(), index);
  return frame;
}

std::optional<Pose> SyntheticSequence::ground_truth_pose(std::size_t index) const {
  if (index >= size()) return std::nullopt;
  return trajectory_[index].T_W_C;
}

RenderedFrame SyntheticSequence::render_clean(std::size_t index) const {
  check_index(index);
  RenderOptions render;
  render.with_color = true;
  render.with_normals = true;
  return render_frame(scene_, options_.intrinsics, trajectory_[index].T_W_C, render);
}

}  // namespace kf::synth
