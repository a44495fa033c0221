#pragma once
// The camera a user describes for a dataset folder: a JSON file (the intrinsics.json of a plain
// depth folder, a camera.json beside any dataset folder) or `--camera fx,fy,cx,cy[,depth_scale]`.
// Precedence, highest first: --camera, --intrinsics PRESET, camera.json, the format's own
// (TUM: ros-default; ICL-NUIM: its published camera; 7-Scenes: 585, 585, 320, 240; a plain
// folder: intrinsics.json).
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/core/camera.hpp"

namespace kf {

inline constexpr const char* kCameraFile = "camera.json";

struct CameraSpec {
  float fx = 0, fy = 0, cx = 0, cy = 0;  // pixels, of the full-size images as stored
  int width = 0, height = 0;             // 0: the size of the first depth image
  std::optional<double> depth_scale;     // raw units per metre (TUM 5000, mm 1000)
  std::optional<double> frame_rate_hz;   // formats without timestamps only
  std::string source;                    // "--camera fx,fy,cx,cy" or the file's path
};

// Reads a camera JSON file: keys fx, fy, cx, cy, and the optional width, height, depth_scale,
// frame_rate; `required` names those of the optional ones this file must have. Throws
// InputError naming the file and the key (missing, unknown, not a positive finite number, not
// a whole number of pixels).
CameraSpec read_camera_file(const std::string& path, const std::vector<std::string>& required = {});

// "fx,fy,cx,cy" or "fx,fy,cx,cy,depth_scale"; throws kf::Error naming --camera and the value.
CameraSpec parse_camera_flag(const std::string& text);

// The intrinsics of `spec` for images of width x height (spec's own size when it has one).
PinholeIntrinsics intrinsics_of(const CameraSpec& spec, int width, int height);

}  // namespace kf
