#include "knobfusion/camera/openni2_source.hpp"

namespace kf {

bool is_openni2_input(const std::string& input) {
  return input.rfind(kOpenni2Scheme, 0) == 0;
}

}  // namespace kf
