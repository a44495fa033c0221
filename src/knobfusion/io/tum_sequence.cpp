#include "knobfusion/io/tum_sequence.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/file_list_sequence.hpp"
#include "knobfusion/io/intrinsics_presets.hpp"
#include "knobfusion/io/timestamp_association.hpp"
#include "knobfusion/io/timestamped_list.hpp"
#include "knobfusion/io/trajectory_io.hpp"

namespace kf {
namespace {

std::vector<double> timestamps_of(const std::vector<TimestampedFile>& files) {
  std::vector<double> t;
  t.reserve(files.size());
  for (const TimestampedFile& f : files) t.push_back(f.timestamp_s);
  return t;
}

std::vector<FrameFiles> depth_with_color(const std::string& folder,
                                         const std::vector<TimestampedFile>& depth,
                                         const std::string& depth_list, double max_time_diff_s) {
  const std::string rgb_list = require_file(folder, "rgb.txt", "needed to load colour");
  const std::vector<TimestampedFile> rgb = read_timestamped_list(rgb_list, folder);
  const std::vector<TimestampMatch> matches =
      associate_timestamps(timestamps_of(depth), timestamps_of(rgb), max_time_diff_s);
  if (matches.empty())
    throw InputError(rgb_list, fmt::format("no colour frame within {} s of any depth frame in {}",
                                           max_time_diff_s, depth_list));
  std::vector<FrameFiles> frames;
  frames.reserve(matches.size());
  for (const TimestampMatch& m : matches)
    frames.push_back({depth[m.first_index].timestamp_s, depth[m.first_index].path,
                      rgb[m.second_index].path, rgb[m.second_index].timestamp_s});
  return frames;
}

}  // namespace

std::unique_ptr<Sequence> open_tum_sequence(const std::string& folder,
                                            const DatasetOptions& options) {
  validate_dataset_options(options);
  require_dataset_folder(folder);
  const std::string depth_list =
      require_file(folder, "depth.txt", "a TUM RGB-D folder lists its depth images in depth.txt");
  const std::vector<TimestampedFile> depth = read_timestamped_list(depth_list, folder);

  FileListSequenceSpec spec;
  spec.name = folder_name(folder);
  if (options.load_color) {
    spec.frames = depth_with_color(folder, depth, depth_list, options.max_time_diff_s);
  } else {
    for (const TimestampedFile& d : depth)
      spec.frames.push_back({d.timestamp_s, d.path, "", std::nullopt});
  }
  const std::string preset =
      options.intrinsics_preset.empty() ? "ros-default" : options.intrinsics_preset;
  spec.full_intrinsics = tum_intrinsics_preset(preset, folder);
  spec.metres_per_unit = 1.0f / 5000.0f;
  spec.half_resolution = options.half_resolution;
  spec.downscale = options.downscale;
  spec.frame_period_s = median_frame_period_s(spec.frames);
  spec.max_ground_truth_gap_s = options.max_time_diff_s;
  if (const std::string gt = optional_file(folder, "groundtruth.txt"); !gt.empty()) {
    spec.has_ground_truth = true;
    spec.ground_truth = read_tum_trajectory(gt);
    spec.ground_truth_path = gt;
  }
  choose_camera(spec, folder, options, "preset " + preset, true);
  return std::make_unique<FileListSequence>(std::move(spec));
}

}  // namespace kf
