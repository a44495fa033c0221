#include "knobfusion/io/seven_scenes_sequence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/file_list_sequence.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

constexpr double kFrameRateHz = 30.0;
constexpr std::uint16_t kNoReading = 65535;

// frame-NNNNNN.depth.png -> NNNNNN, in increasing order.
std::vector<long> depth_frame_numbers(const std::string& folder) {
  static const std::regex kDepthName("frame-([0-9]+)\\.depth\\.png");
  std::vector<long> numbers;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && std::regex_match(name, m, kDepthName))
      numbers.push_back(std::stol(m[1].str()));
  }
  std::sort(numbers.begin(), numbers.end());
  return numbers;
}

std::string frame_file(const std::string& folder, long number, const char* kind) {
  return (fs::path(folder) / fmt::format("frame-{:06d}.{}", number, kind)).string();
}

Pose read_pose_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  Pose T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> T.matrix()(r, c)))
        throw InputError(path,
                         fmt::format("expected 16 numbers (a 4x4 matrix), found {}", r * 4 + c));
  std::string extra;
  if (in >> extra)
    throw InputError(path, fmt::format("unexpected '{}' after the 4x4 matrix", extra));
  const bool last_row = T.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-6);
  // The files round the matrix to a few digits: accept a rotation that far from orthonormal
  // and use the nearest rotation.
  if (!last_row || !is_valid_pose(T, 1e-2))
    throw InputError(path, "the pose is not a rigid transform");
  return orthonormalized(T);
}

}  // namespace

bool is_seven_scenes_folder(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return false;
  static const std::regex kDepthName("frame-[0-9]+\\.depth\\.png");
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (std::regex_match(e.path().filename().string(), kDepthName)) return true;
  return false;
}

std::unique_ptr<Sequence> open_seven_scenes_sequence(const std::string& folder,
                                                     const DatasetOptions& options) {
  validate_dataset_options(options);
  require_dataset_folder(folder);
  if (!options.intrinsics_preset.empty())
    throw Error(
        fmt::format("{}: intrinsics preset '{}' does not apply to 7-Scenes folders (use "
                    "--camera or a camera.json)",
                    folder, options.intrinsics_preset));
  const std::vector<long> numbers = depth_frame_numbers(folder);
  if (numbers.empty()) throw InputError(folder, "no frame-NNNNNN.depth.png files");

  FileListSequenceSpec spec;
  spec.name = folder_name(folder);
  int with_pose = 0;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] != numbers.front() + static_cast<long>(i))
      throw InputError(frame_file(folder, numbers.front() + static_cast<long>(i), "depth.png"),
                       "missing: the frame numbers have a gap");
    const double t = static_cast<double>(i) / kFrameRateHz;
    spec.frames.push_back({t, frame_file(folder, numbers[i], "depth.png"),
                           options.load_color ? frame_file(folder, numbers[i], "color.png") : "",
                           std::nullopt});
    const std::string pose = frame_file(folder, numbers[i], "pose.txt");
    if (fs::exists(pose)) {
      spec.ground_truth.push_back({t, read_pose_file(pose)});
      ++with_pose;
    }
  }
  if (with_pose > 0) {
    spec.has_ground_truth = true;
    spec.ground_truth_path = frame_file(folder, numbers.front(), "pose.txt");
  }
  spec.full_intrinsics = {640, 480, 585.0f, 585.0f, 320.0f, 240.0f};
  spec.metres_per_unit = 1.0f / 1000.0f;
  spec.no_reading_raw = kNoReading;
  spec.half_resolution = options.half_resolution;
  spec.downscale = options.downscale;
  spec.frame_period_s = 1.0 / kFrameRateHz;
  // Ground truth is per frame: interpolation may bridge only a missing pose or two.
  spec.max_ground_truth_gap_s = 2.5 / kFrameRateHz;
  choose_camera(spec, folder, options, "the 7-Scenes camera (585, 585, 320, 240)", false);
  return std::make_unique<FileListSequence>(std::move(spec));
}

}  // namespace kf
