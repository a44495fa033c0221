#pragma once
// One RGB-D frame as a pipeline consumes it.
#include <optional>
#include <string>

#include "knobfusion/core/image.hpp"

namespace kf {

struct RgbdFrame {
  std::size_t index = 0;            // position in its sequence
  double timestamp_s = 0;           // depth timestamp
  DepthImage depth_m;               // metres, 0 = no reading
  std::optional<ColorImage> color;  // registered to depth, same size, when available
  // When the colour was captured, where it is known and not the depth's instant (TUM's streams
  // run free); the pipeline resamples the colour at the depth's instant (align_color_time).
  std::optional<double> color_timestamp_s;
  std::string source;  // file the depth came from (for error messages), may be empty
};

}  // namespace kf
