#include "knobfusion/synth/synthetic_sequence.hpp"

#include <fmt/format.h>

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
  RenderedFrame rendered =
      render_frame(scene_, options_.intrinsics, trajectory_[index].T_W_C, render);
  RgbdFrame frame;
  frame.index = index;
  frame.timestamp_s = trajectory_[index].timestamp_s;
  frame.depth_m = std::move(rendered.depth_m);
  frame.color = std::move(rendered.color);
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
