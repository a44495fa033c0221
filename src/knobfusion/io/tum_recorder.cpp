#include "knobfusion/io/tum_recorder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/image_io.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;
constexpr double kUnitsPerMetre = 5000;  // TUM's

std::FILE* open_list(const fs::path& path, const char* what) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw InputError(path.string(), "cannot create the file");
  std::fprintf(f, "# %s\n# timestamp filename\n", what);
  return f;
}

Depth16Image to_units(const DepthImage& depth_m) {
  Depth16Image raw(depth_m.width(), depth_m.height());
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    const double units = std::round(static_cast<double>(depth_m[i]) * kUnitsPerMetre);
    raw[i] = units >= 1 && units <= 65535 ? static_cast<std::uint16_t>(units) : 0;  // 0: none
  }
  return raw;
}

}  // namespace

TumRecorder::TumRecorder(const std::string& folder, const PinholeIntrinsics& K)
    : folder_(folder), K_(K) {
  std::error_code ec;
  if (fs::exists(fs::path(folder) / "depth.txt", ec))
    throw Error(
        fmt::format("{}: already holds a recording (depth.txt); record into a new folder", folder));
  fs::create_directories(fs::path(folder) / "depth", ec);
  if (!ec) fs::create_directories(fs::path(folder) / "rgb", ec);
  if (ec)
    throw Error(fmt::format("{}: cannot create the recording folder ({})", folder, ec.message()));
  const nlohmann::json camera = {
      {"width", K.width}, {"height", K.height},           {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx},
      {"cy", K.cy},       {"depth_scale", kUnitsPerMetre}};
  std::ofstream(fs::path(folder) / "camera.json") << camera.dump(2) << '\n';
  depth_list_.reset(open_list(fs::path(folder) / "depth.txt", "depth maps"));
  rgb_list_.reset(open_list(fs::path(folder) / "rgb.txt", "color images"));
}

TumRecorder::~TumRecorder() = default;

std::string tum_color_stamp(const RgbdFrame& frame) {
  return fmt::format("{:.6f}", frame.color_timestamp_s.value_or(frame.timestamp_s));
}

void TumRecorder::record(const RgbdFrame& frame) {
  if (frame.depth_m.width() != K_.width || frame.depth_m.height() != K_.height)
    throw Error(fmt::format("{}: frame {} is {}x{}, the recording {}x{}", folder_, frame.index,
                            frame.depth_m.width(), frame.depth_m.height(), K_.width, K_.height));
  const std::string stamp = fmt::format("{:.6f}", frame.timestamp_s);
  const std::string depth_name = "depth/" + stamp + ".png";
  write_png_gray16((fs::path(folder_) / depth_name).string(), to_units(frame.depth_m));
  std::fprintf(depth_list_.get(), "%s %s\n", stamp.c_str(), depth_name.c_str());
  std::fflush(depth_list_.get());
  if (frame.color) {
    const std::string rgb_stamp = tum_color_stamp(frame);
    const std::string rgb_name = "rgb/" + rgb_stamp + ".png";
    write_png_rgb8((fs::path(folder_) / rgb_name).string(), *frame.color);
    std::fprintf(rgb_list_.get(), "%s %s\n", rgb_stamp.c_str(), rgb_name.c_str());
    std::fflush(rgb_list_.get());
  }
  ++frames_;
}

}  // namespace kf
