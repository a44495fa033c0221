#include "knobfusion/io/depth_folder_sequence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/camera_file.hpp"
#include "knobfusion/io/dataset_folder.hpp"
#include "knobfusion/io/file_list_sequence.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> sorted_pngs(const std::string& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (e.is_regular_file() && ext == ".png") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end(), natural_name_less);
  return names;
}

}  // namespace

bool natural_name_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      const std::size_t i0 = i, j0 = j;
      while (i < a.size() && digit(a[i])) ++i;
      while (j < b.size() && digit(b[j])) ++j;
      std::string_view na(a.data() + i0, i - i0), nb(b.data() + j0, j - j0);
      while (na.size() > 1 && na.front() == '0') na.remove_prefix(1);
      while (nb.size() > 1 && nb.front() == '0') nb.remove_prefix(1);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i, ++j;
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // equal up to leading zeros: plain order keeps the sort strict
}

std::unique_ptr<Sequence> open_depth_folder_sequence(const std::string& folder,
                                                     const DatasetOptions& options) {
  require_dataset_folder(folder);
  if (options.load_color)
    throw Error(fmt::format("{}: a plain depth folder has no colour (load_color)", folder));
  if (!options.intrinsics_preset.empty())
    throw Error(
        fmt::format("{}: a plain depth folder takes its intrinsics from {}, not preset "
                    "'{}'",
                    folder, kDepthFolderIntrinsicsFile, options.intrinsics_preset));
  const std::string json_path = require_file(
      folder, kDepthFolderIntrinsicsFile,
      "a plain depth folder needs it: width, height, fx, fy, cx, cy, depth_scale[, frame_rate]");
  const CameraSpec camera = read_camera_file(json_path, {"width", "height", "depth_scale"});
  const double frame_rate_hz = camera.frame_rate_hz.value_or(30.0);
  const std::vector<std::string> names = sorted_pngs(folder);
  if (names.empty()) throw InputError(folder, "no .png depth images in the folder");

  FileListSequenceSpec spec;
  spec.name = folder_name(folder);
  for (std::size_t i = 0; i < names.size(); ++i)
    spec.frames.push_back({static_cast<double>(i) / frame_rate_hz,
                           (fs::path(folder) / names[i]).string(), "", std::nullopt});
  spec.full_intrinsics = intrinsics_of(camera, camera.width, camera.height);
  spec.metres_per_unit = static_cast<float>(1.0 / *camera.depth_scale);
  spec.half_resolution = options.half_resolution;
  spec.downscale = options.downscale;
  spec.frame_period_s = 1.0 / frame_rate_hz;
  choose_camera(spec, folder, options, json_path, false);
  return std::make_unique<FileListSequence>(std::move(spec));
}

}  // namespace kf
