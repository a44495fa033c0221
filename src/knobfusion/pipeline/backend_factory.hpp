#pragma once
// Backends by name: "cpu" (the reference) or "opencl" (the knob-parameterised kernels).
#include <memory>
#include <string>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/pipeline/pipeline_config.hpp"

namespace kf {

struct BackendChoice {
  std::string map_backend = "cpu";  // fusion, ray casting (and combined)
  std::string icp_backend = "cpu";
  std::string device;  // OpenCL device spec (see ClDevice::open)
  // OpenCL knobs: a preset (empty: the one made for the device's type, cpu-fast on a CPU,
  // gpu on a GPU, else default), then per-kernel overrides. The algorithm knobs (ray casting's
  // interpolate / refine / minmax, ICP's point and normal interpolation) follow the pipeline
  // settings; a preset or override that names one with another value is refused.
  std::string preset;
  std::string fusion_knobs, raycast_knobs, combined_knobs, icp_knobs;
  bool combined = false;  // fuse + cast with the Combined kernel
};

std::unique_ptr<MapBackend> make_map_backend(const BackendChoice& choice,
                                             const PipelineConfig& config, int width, int height);
std::unique_ptr<IcpBackend> make_icp_backend(const BackendChoice& choice,
                                             const PipelineConfig& config, int width, int height);

// What the chosen backends are, for the run report: device and knob sets (empty for cpu).
std::string describe_backends(const BackendChoice& choice, const PipelineConfig& config);

// Whether this build has the OpenCL backend.
bool opencl_available();

}  // namespace kf
