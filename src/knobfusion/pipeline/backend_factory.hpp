#pragma once
// The backends a config names: "cpu" (the reference) or "opencl" (the knob-parameterised
// kernels).
#include <memory>
#include <string>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/pipeline/pipeline_config.hpp"

namespace kf {

class ClDevice;

// The OpenCL devices opened for backends, one per device spec, so that every backend on a
// device shares its context, queue and program cache. Owned by whoever makes backends (a run,
// the server's session); without the OpenCL backend in the build it opens nothing.
class DeviceRegistry {
 public:
  DeviceRegistry();
  ~DeviceRegistry();
  DeviceRegistry(const DeviceRegistry&) = delete;
  DeviceRegistry& operator=(const DeviceRegistry&) = delete;

  // The device of `spec` (see ClDevice::open), opened on first use; throws kf::Error when
  // there is none or the build has no OpenCL backend.
  std::shared_ptr<ClDevice> device(const std::string& spec);

 private:
  struct Devices;
  std::unique_ptr<Devices> devices_;
};

// The backends of config.backend (see backend_config.hpp).
std::unique_ptr<MapBackend> make_map_backend(const PipelineConfig& config, DeviceRegistry& devices,
                                             int width, int height);
std::unique_ptr<IcpBackend> make_icp_backend(const PipelineConfig& config, DeviceRegistry& devices,
                                             int width, int height);

// What the chosen backends are, for the run report: device, preset and knob sets (empty for
// cpu).
std::string describe_backends(const PipelineConfig& config, DeviceRegistry& devices);

// Whether this build has the OpenCL backend.
bool opencl_available();

}  // namespace kf
