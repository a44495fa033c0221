#include "knobfusion/pipeline/fed_frames.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"

namespace kf {

RgbdFrame FedFrames::load(std::size_t index) const {
  throw Error(
      fmt::format("{}: frame {} was fed, not recorded, and cannot be loaded again", name_, index));
}

}  // namespace kf
