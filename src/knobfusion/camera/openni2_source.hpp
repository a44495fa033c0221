#pragma once
// A live OpenNI2 camera as a Sequence: `openni2://` (the first device) or `openni2://URI` (a
// device URI, or an .oni recording). Frames arrive in order (load(i) waits for frame i, from
// one thread: the prefetcher's); the sequence is as long as `max_frames` (0: until stopped).
// Depth in millimetres, registered to colour when the device can; the camera from the depth
// stream's field of view unless --camera says otherwise.
#include <memory>
#include <string>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/dataset_options.hpp"

namespace kf {

inline constexpr const char* kOpenni2Scheme = "openni2://";

bool is_openni2_input(const std::string& input);

// Throws kf::Error saying what is missing: a build without OpenNI2, no device connected, a
// device without a depth stream.
std::unique_ptr<Sequence> open_openni2(const std::string& input, const DatasetOptions& options,
                                       std::size_t max_frames);

}  // namespace kf
