#pragma once
// A sequence folder of Microsoft's 7-Scenes (e.g. redkitchen/seq-01): frame-NNNNNN.depth.png
// (16-bit, millimetres, 65535 = no reading), frame-NNNNNN.color.png (8-bit RGB; 7-Scenes does
// not register it to the depth camera, so fused colour is approximate) and frame-NNNNNN.pose.txt
// (the 4x4 camera-to-world matrix T_W_C, the ground truth). No timestamps: frame i is at
// i / 30 s. Camera: fx = fy = 585, cx = 320, cy = 240 at 640x480, unless --camera or a
// camera.json says otherwise (camera_file.hpp).
#include <memory>
#include <string>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/dataset_options.hpp"

namespace kf {

// True when the folder holds frame-*.depth.png files.
bool is_seven_scenes_folder(const std::string& folder);

// Throws InputError naming the file: no depth frames, a frame number missing in the run, a
// pose file that is not 4x4 numbers or not a rigid transform. A preset (--intrinsics) is
// refused (7-Scenes has its own camera).
std::unique_ptr<Sequence> open_seven_scenes_sequence(const std::string& folder,
                                                     const DatasetOptions& options = {});

}  // namespace kf
