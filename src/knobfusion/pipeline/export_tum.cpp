#include "knobfusion/pipeline/export_tum.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/trajectory_io.hpp"
#include "knobfusion/io/tum_recorder.hpp"

namespace kf {

namespace {

using File = std::unique_ptr<FILE, int (*)(FILE*)>;

File open_text(const std::filesystem::path& path) {
  File f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  return f;
}

}  // namespace

ExportStats export_tum_folder(const Sequence& sequence, const std::string& dir,
                              std::size_t max_frames) {
  namespace fs = std::filesystem;
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root / "depth", ec);
  fs::create_directories(root / "rgb", ec);
  if (ec) throw Error(fmt::format("{}: cannot create folder ({})", dir, ec.message()));
  File depth_list = open_text(root / "depth.txt"), rgb_list = open_text(root / "rgb.txt");
  std::fprintf(depth_list.get(),
               "# depth maps\n# exported by knobfusion from %s\n# timestamp filename\n",
               sequence.name().c_str());
  std::fprintf(rgb_list.get(),
               "# color images\n# exported by knobfusion from %s\n# timestamp filename\n",
               sequence.name().c_str());
  ExportStats stats;
  const std::size_t n = std::min(max_frames, sequence.size());
  for (std::size_t i = 0; i < n; ++i) {
    const RgbdFrame frame = sequence.load(i);
    Depth16Image raw(frame.depth_m.width(), frame.depth_m.height(), 0);
    for (std::size_t p = 0; p < raw.size(); ++p) {
      const double v = std::round(static_cast<double>(frame.depth_m[p]) * 5000.0);
      if (v > 65535.0) ++stats.clipped_depths;
      raw[p] = v > 0 && v <= 65535.0 ? static_cast<std::uint16_t>(v) : 0;
    }
    const std::string stamp = fmt::format("{:.6f}", frame.timestamp_s);
    write_png_gray16((root / "depth" / (stamp + ".png")).string(), raw);
    std::fprintf(depth_list.get(), "%s depth/%s.png\n", stamp.c_str(), stamp.c_str());
    if (frame.color) {
      const std::string rgb_stamp = tum_color_stamp(frame);
      write_png_rgb8((root / "rgb" / (rgb_stamp + ".png")).string(), *frame.color);
      std::fprintf(rgb_list.get(), "%s rgb/%s.png\n", rgb_stamp.c_str(), rgb_stamp.c_str());
    }
    ++stats.frames;
  }
  if (const Trajectory* gt = sequence.ground_truth())
    write_tum_trajectory((root / "groundtruth.txt").string(), *gt);
  const PinholeIntrinsics K = sequence.intrinsics();
  File note = open_text(root / "intrinsics.txt");
  std::fprintf(note.get(),
               "# pinhole intrinsics of these images (no distortion)\n%d %d %.6f %.6f %.6f %.6f\n",
               K.width, K.height, K.fx, K.fy, K.cx, K.cy);
  return stats;
}

}  // namespace kf
