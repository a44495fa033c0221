#include "knobfusion/pipeline/backend_config.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"

namespace kf {

void validate(const BackendConfig& config) {
  for (const auto& [field, value] :
       {std::pair{"backend.map", &config.map}, std::pair{"backend.icp", &config.icp}})
    if (*value != "cpu" && *value != "opencl")
      throw Error(fmt::format("{} = '{}': expected cpu or opencl", field, *value));
}

}  // namespace kf
