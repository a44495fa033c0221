#pragma once
// The one place an input string becomes a Sequence: "synthetic[:...]" (synth/), a live camera
// "openni2://[URI]" (camera/) or a dataset folder (io/: TUM RGB-D, ICL-NUIM, 7-Scenes, plain
// depth folder).
#include <memory>
#include <string>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/dataset_options.hpp"

namespace kf {

inline constexpr const char* kDefaultInput = "synthetic";

bool is_synthetic_spec(const std::string& input);
// `max_frames`: how long a live camera's sequence is (0: until the process stops it).
std::unique_ptr<Sequence> open_input(const std::string& input, const DatasetOptions& options,
                                     std::size_t max_frames = 0);

}  // namespace kf
