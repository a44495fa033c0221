#include "camera_flags.hpp"

#include "knobfusion/io/camera_file.hpp"

namespace kf::cli {

void add_camera_options(CLI::App* app, DatasetOptions& dataset) {
  app->add_option("--intrinsics", dataset.intrinsics_preset,
                  "TUM intrinsics preset: ros-default, freiburg1, freiburg2, freiburg3, auto "
                  "(default: the folder's camera.json, else the folder type's own)");
  app->add_option_function<std::string>(
      "--camera", [&dataset](const std::string& text) { dataset.camera = parse_camera_flag(text); },
      "the camera of the images as stored, fx,fy,cx,cy[,depth_scale] (pixels; raw depth units "
      "per metre); overrides --intrinsics, camera.json and the folder type's own");
}

}  // namespace kf::cli
