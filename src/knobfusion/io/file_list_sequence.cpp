#include "knobfusion/io/file_list_sequence.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/camera_file.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/trajectory_io.hpp"

namespace kf {
namespace {

// Re-throws an image reader's InputError with the frame index added after the path.
template <class Load>
auto with_frame_context(std::size_t index, const std::string& sequence, Load&& load) {
  try {
    return load();
  } catch (const InputError& e) {
    std::string what = e.what();
    const std::string prefix = e.path() + ": ";
    if (what.rfind(prefix, 0) == 0) what.erase(0, prefix.size());
    throw InputError(e.path(), e.line(), fmt::format("frame {} of {}: {}", index, sequence, what));
  }
}

}  // namespace

FileListSequence::FileListSequence(FileListSequenceSpec spec) : spec_(std::move(spec)) {
  if (spec_.frames.empty()) throw InputError(spec_.name, "sequence has no frames");
  intrinsics_ =
      spec_.half_resolution ? spec_.full_intrinsics.downsampled(2) : spec_.full_intrinsics;
  if (!spec_.has_ground_truth) return;
  if (spec_.ground_truth.empty()) throw InputError(spec_.ground_truth_path, "no poses");
  const bool any_covered = std::any_of(spec_.frames.begin(), spec_.frames.end(), [&](auto& f) {
    return interpolate_pose(spec_.ground_truth, f.timestamp_s, spec_.max_ground_truth_gap_s)
        .has_value();
  });
  if (!any_covered)
    throw InputError(
        spec_.ground_truth_path,
        fmt::format("ground truth ({:.6f} .. {:.6f} s) overlaps no depth frame "
                    "({:.6f} .. {:.6f} s, max gap {} s)",
                    spec_.ground_truth.front().timestamp_s, spec_.ground_truth.back().timestamp_s,
                    spec_.frames.front().timestamp_s, spec_.frames.back().timestamp_s,
                    spec_.max_ground_truth_gap_s));
}

DepthImage FileListSequence::load_depth(std::size_t index) const {
  const ImageSize size{spec_.full_intrinsics.width, spec_.full_intrinsics.height};
  const std::string& path = spec_.frames[index].depth_path;
  DepthImage depth_m = with_frame_context(index, spec_.name, [&] {
    return depth_from_raw(read_png_gray16(path, size), spec_.metres_per_unit, spec_.no_reading_raw);
  });
  if (spec_.flip_rows) flip_rows(depth_m);
  return spec_.half_resolution ? downscale_depth_2x(depth_m, spec_.downscale) : depth_m;
}

ColorImage FileListSequence::load_color(std::size_t index) const {
  const ImageSize size{spec_.full_intrinsics.width, spec_.full_intrinsics.height};
  const std::string& path = spec_.frames[index].color_path;
  ColorImage color =
      with_frame_context(index, spec_.name, [&] { return read_color_image(path, size); });
  if (spec_.flip_rows) flip_rows(color);
  return spec_.half_resolution ? downscale_color_2x(color) : color;
}

RgbdFrame FileListSequence::load(std::size_t index) const {
  if (index >= spec_.frames.size())
    throw Error(
        fmt::format("{}: frame {} out of range (size {})", spec_.name, index, spec_.frames.size()));
  RgbdFrame frame;
  frame.index = index;
  frame.timestamp_s = spec_.frames[index].timestamp_s;
  frame.color_timestamp_s = spec_.frames[index].color_timestamp_s;
  frame.source = spec_.frames[index].depth_path;
  frame.depth_m = load_depth(index);
  if (!spec_.frames[index].color_path.empty()) frame.color = load_color(index);
  return frame;
}

const Trajectory* FileListSequence::ground_truth() const {
  return spec_.has_ground_truth ? &spec_.ground_truth : nullptr;
}

std::optional<Pose> FileListSequence::ground_truth_pose(std::size_t index) const {
  if (!spec_.has_ground_truth || index >= spec_.frames.size()) return std::nullopt;
  return interpolate_pose(spec_.ground_truth, spec_.frames[index].timestamp_s,
                          spec_.max_ground_truth_gap_s);
}

void choose_camera(FileListSequenceSpec& spec, const std::string& folder,
                   const DatasetOptions& options, const std::string& own_source, bool stamped) {
  std::optional<CameraSpec> chosen = options.camera;
  if (!chosen && options.intrinsics_preset.empty())
    if (const std::string file = optional_file(folder, kCameraFile); !file.empty())
      chosen = read_camera_file(file);
  if (!chosen) {
    spec.intrinsics_source = own_source;
    return;
  }
  int width = chosen->width, height = chosen->height;
  if (width == 0 && !spec.frames.empty()) {  // the images' own size
    const Depth16Image first = with_frame_context(
        0, spec.name, [&] { return read_png_gray16(spec.frames.front().depth_path); });
    width = first.width(), height = first.height();
  }
  spec.full_intrinsics = intrinsics_of(*chosen, width, height);
  spec.flip_rows = false;  // the camera describes the images as stored
  if (chosen->depth_scale) spec.metres_per_unit = static_cast<float>(1.0 / *chosen->depth_scale);
  if (chosen->frame_rate_hz) {
    if (stamped)
      throw InputError(chosen->source,
                       "'frame_rate' applies to folders without timestamps; this one has them");
    for (std::size_t i = 0; i < spec.frames.size(); ++i)
      spec.frames[i].timestamp_s = static_cast<double>(i) / *chosen->frame_rate_hz;
    spec.frame_period_s = 1.0 / *chosen->frame_rate_hz;
  }
  spec.intrinsics_source = chosen->source;
}

double median_frame_period_s(const std::vector<FrameFiles>& frames) {
  if (frames.size() < 2) return 1.0 / 30.0;
  std::vector<double> gaps;
  gaps.reserve(frames.size() - 1);
  for (std::size_t i = 1; i < frames.size(); ++i)
    gaps.push_back(frames[i].timestamp_s - frames[i - 1].timestamp_s);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

}  // namespace kf
