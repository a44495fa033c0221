#pragma once
// One entry point for every dataset folder the readers understand.
#include <memory>
#include <string>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/dataset_options.hpp"

namespace kf {

// The folder layouts open_dataset_folder can tell apart.
enum class DatasetFormat { kTum, kIclNuim, kDepthFolder, kSevenScenes };

// Detection, in order:
//   1. intrinsics.json                                  -> plain depth folder
//   2. a *.gt.freiburg file, or associations.txt without depth.txt, or a folder name that is
//      an ICL-NUIM sequence's (living_room_traj*, office_room_traj*, traj<k>[n]_frei_png, or a
//      name with the word "icl"/"iclnuim"/"nuim")      -> ICL-NUIM
//   3. depth.txt                                        -> TUM RGB-D
//   4. frame-NNNNNN.depth.png files                     -> 7-Scenes
// options.format ("tum", "icl-nuim", "7-scenes", "folder") skips detection. Throws InputError
// naming the folder and what was looked for when it is none of them, or kf::Error for an unknown
// format.
DatasetFormat detect_dataset_format(const std::string& folder, const DatasetOptions& options = {});

std::unique_ptr<Sequence> open_dataset_folder(const std::string& path,
                                              const DatasetOptions& options = {});

const char* dataset_format_name(DatasetFormat format);

}  // namespace kf
