#pragma once
// Which backend runs each stage, and the OpenCL design: the "backend" section of PipelineConfig
// (the --config JSON and report.json's "settings"), set by the same flags on `run` and `serve`.
#include <string>

namespace kf {

// OpenCL knob sets per kernel, "knob=value,..." onto the preset's (empty: the preset's own).
struct BackendKnobs {
  std::string fusion, raycast, combined, icp;
};

struct BackendConfig {
  std::string map = "cpu";  // "cpu" or "opencl": fusion and ray casting (or Combined)
  std::string icp = "cpu";  // "cpu" or "opencl"
  std::string device;       // OpenCL device: "P:D" or part of its name ("": first GPU, else first)
  // OpenCL knob preset ("": the one made for the device's type: cpu-fast on a CPU device, gpu
  // on a GPU, else default). The algorithm knobs (ray casting's interpolate / refine / minmax,
  // ICP's point and normal interpolation) follow the pipeline settings; a preset or knob set
  // that names one with another value is refused.
  std::string preset;
  BackendKnobs knobs;
  bool combined = false;  // fuse and ray cast with the paper's Combined kernel (Algorithm 1)
};

// Throws kf::Error naming the field when a backend is neither "cpu" nor "opencl".
void validate(const BackendConfig& config);

}  // namespace kf
