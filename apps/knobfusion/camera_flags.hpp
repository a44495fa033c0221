#pragma once
// The camera flags of the commands that read a dataset folder: --intrinsics PRESET and
// --camera fx,fy,cx,cy[,depth_scale] (io/camera_file.hpp has the precedence).
#include <CLI/CLI.hpp>

#include "knobfusion/io/dataset_options.hpp"

namespace kf::cli {

void add_camera_options(CLI::App* app, DatasetOptions& dataset);

}  // namespace kf::cli
