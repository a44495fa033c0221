#include "knobfusion/core/data_dir.hpp"

#include <cstdlib>

#ifndef KF_DEFAULT_DATA_DIR
#error "KF_DEFAULT_DATA_DIR is set by CMake (the CMake cache variable of that name)"
#endif

namespace kf {

std::string shared_data_dir() {
  if (const char* env = std::getenv("KF_DATA_DIR"); env != nullptr && env[0] != '\0') return env;
  return KF_DEFAULT_DATA_DIR;
}

}  // namespace kf
