#pragma once
// How open_dataset_folder and the individual readers load a dataset folder.
#include <optional>
#include <string>

#include "knobfusion/io/camera_file.hpp"
#include "knobfusion/io/image_resample.hpp"

namespace kf {

struct DatasetOptions {
  // Halve 640x480 to 320x240 as the paper does (see downscale_depth_2x for the depth rule).
  bool half_resolution = true;
  // Intrinsics of a TUM RGB-D folder: "ros-default" (525, 525, 319.5, 239.5; what the TUM
  // benchmark recommends for its registered depth), "freiburg1", "freiburg2", "freiburg3"
  // (the colour calibrations) or "auto" (by the folder name: freiburg1/2/3 or fr1/fr2/fr3,
  // else ros-default). Empty means the folder type's own: ros-default for TUM, the published
  // camera for ICL-NUIM, intrinsics.json for a plain folder (those two accept no preset).
  std::string intrinsics_preset;
  // --camera: overrides every other source of intrinsics (camera_file.hpp has the precedence).
  std::optional<CameraSpec> camera;
  // Load registered colour (TUM: rgb.txt, associated to depth; frames without a colour match
  // are then dropped, as associate.py drops them). Off: colour files are not even opened.
  bool load_color = false;
  // Nearest-timestamp association limit for colour and ground truth (TUM's usual 0.02 s).
  double max_time_diff_s = 0.02;
  // "auto" (detect), "tum", "icl-nuim", "7-scenes" or "folder": skips detection in
  // open_dataset_folder.
  std::string format = "auto";
  DepthDownscaleOptions downscale;
};

}  // namespace kf
