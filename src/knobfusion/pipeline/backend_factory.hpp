#pragma once
// The backends a config names: "cpu" (the reference) or "opencl" (the knob-parameterised
// kernels).
#include <memory>
#include <string>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/pipeline/pipeline_config.hpp"

namespace kf {

// The backends of config.backend (see backend_config.hpp).
std::unique_ptr<MapBackend> make_map_backend(const PipelineConfig& config, int width, int height);
std::unique_ptr<IcpBackend> make_icp_backend(const PipelineConfig& config, int width, int height);

// What the chosen backends are, for the run report: device, preset and knob sets (empty for
// cpu).
std::string describe_backends(const PipelineConfig& config);

// Whether this build has the OpenCL backend.
bool opencl_available();

}  // namespace kf
