#include "knobfusion/io/icl_nuim_sequence.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/file_list_sequence.hpp"
#include "knobfusion/io/intrinsics_presets.hpp"
#include "knobfusion/io/timestamp_association.hpp"
#include "knobfusion/io/timestamped_list.hpp"
#include "knobfusion/io/trajectory_io.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

void frames_to_seconds(std::vector<TimestampedFile>& files) {
  for (TimestampedFile& f : files) f.timestamp_s /= kIclNuimFrameRateHz;
}

// Frames from depth.txt (+ rgb.txt associated by timestamp when colour is wanted).
std::vector<FrameFiles> frames_from_lists(const std::string& folder, const std::string& depth_list,
                                          const DatasetOptions& options) {
  std::vector<TimestampedFile> depth = read_timestamped_list(depth_list, folder);
  frames_to_seconds(depth);
  std::vector<FrameFiles> frames;
  if (!options.load_color) {
    for (const TimestampedFile& d : depth)
      frames.push_back({d.timestamp_s, d.path, "", std::nullopt});
    return frames;
  }
  const std::string rgb_list = require_file(folder, "rgb.txt", "needed to load colour");
  std::vector<TimestampedFile> rgb = read_timestamped_list(rgb_list, folder);
  frames_to_seconds(rgb);
  std::vector<double> td, tc;
  for (const auto& d : depth) td.push_back(d.timestamp_s);
  for (const auto& c : rgb) tc.push_back(c.timestamp_s);
  for (const TimestampMatch& m : associate_timestamps(td, tc, options.max_time_diff_s))
    frames.push_back({depth[m.first_index].timestamp_s, depth[m.first_index].path,
                      rgb[m.second_index].path, std::nullopt});  // rendered at one instant
  if (frames.empty())
    throw InputError(rgb_list, fmt::format("no colour frame within {} s of any depth frame in {}",
                                           options.max_time_diff_s, depth_list));
  return frames;
}

std::vector<FrameFiles> frames_from_associations(const std::string& folder, const std::string& list,
                                                 const DatasetOptions& options) {
  AssociatedFiles pairs = read_association_list(list, folder);
  frames_to_seconds(pairs.depth);
  std::vector<FrameFiles> frames;
  for (std::size_t i = 0; i < pairs.depth.size(); ++i)
    frames.push_back({pairs.depth[i].timestamp_s, pairs.depth[i].path,
                      options.load_color ? pairs.color[i].path : std::string(), std::nullopt});
  return frames;
}

// groundtruth.txt, else the one *.gt.freiburg file; "" when there is none.
std::string find_ground_truth(const std::string& folder) {
  if (std::string gt = optional_file(folder, "groundtruth.txt"); !gt.empty()) return gt;
  std::vector<std::string> found;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.ends_with(".gt.freiburg")) found.push_back(e.path().string());
  }
  if (found.size() > 1)
    throw InputError(folder, fmt::format("several ground-truth files ({}); keep one or name it "
                                         "groundtruth.txt",
                                         fmt::join(found, ", ")));
  return found.empty() ? std::string() : found.front();
}

}  // namespace

PinholeIntrinsics icl_nuim_flipped_intrinsics() {
  using C = IclNuimPublishedCamera;
  return {C::kWidth, C::kHeight, C::kFx,
          -C::kFy,   C::kCx,     static_cast<float>(C::kHeight - 1) - C::kCy};
}

std::unique_ptr<Sequence> open_icl_nuim_sequence(const std::string& folder,
                                                 const DatasetOptions& options) {
  if (!options.intrinsics_preset.empty() && options.intrinsics_preset != "icl-nuim")
    throw Error(
        fmt::format("intrinsics preset '{}' does not apply to ICL-NUIM folders ({}); "
                    "leave it empty",
                    options.intrinsics_preset, folder));
  validate_dataset_options(options);
  require_dataset_folder(folder);
  FileListSequenceSpec spec;
  spec.name = folder_name(folder);
  if (std::string depth_list = optional_file(folder, "depth.txt"); !depth_list.empty()) {
    spec.frames = frames_from_lists(folder, depth_list, options);
  } else if (std::string assoc = optional_file(folder, "associations.txt"); !assoc.empty()) {
    spec.frames = frames_from_associations(folder, assoc, options);
  } else {
    throw InputError(folder, "not an ICL-NUIM folder: looked for depth.txt or associations.txt");
  }
  spec.full_intrinsics = icl_nuim_flipped_intrinsics();
  spec.flip_rows = true;
  spec.metres_per_unit = 1.0f / 5000.0f;
  spec.half_resolution = options.half_resolution;
  spec.downscale = options.downscale;
  spec.frame_period_s = 1.0 / kIclNuimFrameRateHz;
  spec.max_ground_truth_gap_s = options.max_time_diff_s;
  if (const std::string gt = find_ground_truth(folder); !gt.empty()) {
    spec.has_ground_truth = true;
    spec.ground_truth = read_tum_trajectory(gt);
    for (StampedPose& p : spec.ground_truth) p.timestamp_s /= kIclNuimFrameRateHz;
    spec.ground_truth_path = gt;
  }
  choose_camera(spec, folder, options, "the published ICL-NUIM camera", true);
  return std::make_unique<FileListSequence>(std::move(spec));
}

}  // namespace kf
