#include "knobfusion/io/dataset_folder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "knobfusion/core/error.hpp"

namespace kf {

namespace fs = std::filesystem;

void validate_dataset_options(const DatasetOptions& options) {
  if (!(options.max_time_diff_s > 0) || !std::isfinite(options.max_time_diff_s))
    throw Error(fmt::format("max_time_diff_s must be positive, got {}", options.max_time_diff_s));
  if (options.camera && !options.intrinsics_preset.empty())
    throw Error(fmt::format("--camera and --intrinsics {} both give the camera: choose one",
                            options.intrinsics_preset));
}

void require_dataset_folder(const std::string& folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw InputError(folder, "dataset folder not found");
  if (!fs::is_directory(folder, ec)) throw InputError(folder, "is not a folder");
}

std::string require_file(const std::string& folder, const std::string& name,
                         const std::string& why_needed) {
  const std::string path = (fs::path(folder) / name).string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "not found (" + why_needed + ")");
  return path;
}

std::string optional_file(const std::string& folder, const std::string& name) {
  const std::string path = (fs::path(folder) / name).string();
  std::error_code ec;
  return fs::is_regular_file(path, ec) ? path : std::string();
}

std::string folder_name(const std::string& folder) {
  fs::path p(folder);
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace kf
