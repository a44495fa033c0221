#include "knobfusion/io/open_dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <regex>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/depth_folder_sequence.hpp"
#include "knobfusion/io/icl_nuim_sequence.hpp"
#include "knobfusion/io/seven_scenes_sequence.hpp"
#include "knobfusion/io/tum_sequence.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

bool has_gt_freiburg(const std::string& folder) {
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && e.path().filename().string().ends_with(".gt.freiburg")) return true;
  return false;
}

bool has_icl_nuim_name(const std::string& folder) {
  std::string name = folder_name(folder);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::regex kSequenceName(
      "(living_?room|office_?room)_?traj[0-9].*|traj[0-9]n?_frei_png|(.*[^a-z0-9])?(icl|iclnuim|"
      "icl_nuim|nuim)([^a-z0-9].*)?");
  return std::regex_match(name, kSequenceName);
}

}  // namespace

const char* dataset_format_name(DatasetFormat format) {
  switch (format) {
    case DatasetFormat::kTum:
      return "tum";
    case DatasetFormat::kIclNuim:
      return "icl-nuim";
    case DatasetFormat::kDepthFolder:
      return "folder";
    case DatasetFormat::kSevenScenes:
      return "7-scenes";
  }
  return "?";
}

DatasetFormat detect_dataset_format(const std::string& folder, const DatasetOptions& options) {
  if (options.format == "tum") return DatasetFormat::kTum;
  if (options.format == "icl-nuim") return DatasetFormat::kIclNuim;
  if (options.format == "folder") return DatasetFormat::kDepthFolder;
  if (options.format == "7-scenes") return DatasetFormat::kSevenScenes;
  if (options.format != "auto")
    throw Error(fmt::format(
        "unknown dataset format '{}' (expected auto, tum, icl-nuim, 7-scenes or folder)",
        options.format));
  require_dataset_folder(folder);
  if (!optional_file(folder, kDepthFolderIntrinsicsFile).empty())
    return DatasetFormat::kDepthFolder;
  const bool depth_list = !optional_file(folder, "depth.txt").empty();
  const bool associations = !optional_file(folder, "associations.txt").empty();
  if (depth_list || associations) {
    if (has_gt_freiburg(folder) || (associations && !depth_list) || has_icl_nuim_name(folder))
      return DatasetFormat::kIclNuim;
    return DatasetFormat::kTum;
  }
  if (is_seven_scenes_folder(folder)) return DatasetFormat::kSevenScenes;
  throw InputError(folder, fmt::format("not a dataset folder: looked for {} (plain depth folder), "
                                       "depth.txt (TUM RGB-D or ICL-NUIM), associations.txt "
                                       "(ICL-NUIM) and frame-NNNNNN.depth.png (7-Scenes)",
                                       kDepthFolderIntrinsicsFile));
}

std::unique_ptr<Sequence> open_dataset_folder(const std::string& path,
                                              const DatasetOptions& options) {
  switch (detect_dataset_format(path, options)) {
    case DatasetFormat::kTum:
      return open_tum_sequence(path, options);
    case DatasetFormat::kIclNuim:
      return open_icl_nuim_sequence(path, options);
    case DatasetFormat::kDepthFolder:
      return open_depth_folder_sequence(path, options);
    case DatasetFormat::kSevenScenes:
      return open_seven_scenes_sequence(path, options);
  }
  throw Error("unreachable dataset format");
}

}  // namespace kf
