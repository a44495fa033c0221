#include "knobfusion/pipeline/backend_factory.hpp"

#include <fmt/format.h>

#include <map>
#include <mutex>
#include <vector>

#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/core/error.hpp"
#ifdef KF_HAVE_OPENCL
#include "knobfusion/backend/opencl/knobs/presets.hpp"
#include "knobfusion/backend/opencl/opencl_icp_backend.hpp"
#include "knobfusion/backend/opencl/opencl_map_backend.hpp"
#endif

namespace kf {

bool opencl_available() {
#ifdef KF_HAVE_OPENCL
  return true;
#else
  return false;
#endif
}

struct DeviceRegistry::Devices {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<ClDevice>> by_spec;
};

DeviceRegistry::DeviceRegistry() : devices_(std::make_unique<Devices>()) {}
DeviceRegistry::~DeviceRegistry() = default;

std::shared_ptr<ClDevice> DeviceRegistry::device(const std::string& spec) {
#ifdef KF_HAVE_OPENCL
  const std::lock_guard<std::mutex> lock(devices_->mutex);
  std::shared_ptr<ClDevice>& device = devices_->by_spec[spec];
  if (!device) device = ClDevice::open(spec);
  return device;
#else
  throw Error(fmt::format("no OpenCL device '{}': this build has no OpenCL backend", spec));
#endif
}

#ifdef KF_HAVE_OPENCL
namespace {

// --preset, or the preset made for the device's type.
std::string effective_preset(const BackendConfig& choice, DeviceRegistry& devices) {
  if (!choice.preset.empty()) return choice.preset;
  const std::string& type = devices.device(choice.device)->info().type;
  return type == "cpu" ? "cpu-fast" : type == "gpu" ? "gpu" : "default";
}

// The knobs that choose the algorithm rather than how it runs: they follow the pipeline
// settings, so that the CPU and OpenCL backends run the same algorithm from one config.
struct AlgorithmKnob {
  const char* knob;
  const char* setting;
  int value;  // the setting's value as the knob's
};

std::vector<AlgorithmKnob> algorithm_knobs(KernelKind kind, const PipelineConfig& c) {
  if (kind == KernelKind::kRaycast)
    return {{"interpolate", "raycast.interpolate", c.raycast.interpolate ? 1 : 0},
            {"refine", "raycast.refine", c.raycast.refine ? 1 : 0},
            {"minmax", "raycast.minmax", c.raycast.minmax}};
  if (kind == KernelKind::kIcp)
    return {{"point_interpolation", "icp.interpolate_points", c.icp.interpolate_points ? 1 : 0},
            {"normal_interpolation", "icp.interpolate_normals", c.icp.interpolate_normals ? 1 : 0}};
  return {};
}

// Whether the knob set text (`--knobs-*`: names, paper names or CSV columns, an optional kernel
// prefix, or @file.json) sets `knob`: parsed onto two bases that differ in it, it agrees.
bool text_sets_knob(const KnobSet& base, const std::string& text, const KnobDef& knob) {
  if (text.empty() || knob.values.size() < 2) return false;
  KnobSet other = base;
  other.set(knob.name, base.get(knob.name) == knob.values[0] ? knob.values[1] : knob.values[0]);
  return KnobSet::parse_onto(base, text).get(knob.name) ==
         KnobSet::parse_onto(other, text).get(knob.name);
}

KnobSet knobs_for(KernelKind kind, const PipelineConfig& config, DeviceRegistry& devices) {
  const BackendConfig& choice = config.backend;
  const std::string preset = effective_preset(choice, devices);
  const KnobPreset& p = knob_preset(preset);
  const std::string& text = kind == KernelKind::kFusion     ? choice.knobs.fusion
                            : kind == KernelKind::kRaycast  ? choice.knobs.raycast
                            : kind == KernelKind::kCombined ? choice.knobs.combined
                                                            : choice.knobs.icp;
  KnobSet set = p.get(kind);
  if (!text.empty()) set = KnobSet::parse_onto(set, text);
  for (const AlgorithmKnob& a : algorithm_knobs(kind, config)) {
    const KnobDef& def = *knob_space(kind).find(a.knob);
    const bool from_text = text_sets_knob(p.get(kind), text, def);
    if ((from_text || text_sets_knob(KnobSet(kind), p.text(kind), def)) &&
        set.get(a.knob) != a.value)
      throw Error(fmt::format(
          "{} sets {} {}={}, but the settings have {} = {}; the algorithm follows the settings: "
          "change the setting (its flag or --config) or the knob",
          from_text ? fmt::format("--knobs-{}", kernel_kind_name(kind))
                    : fmt::format("preset '{}'", preset),
          kernel_kind_name(kind), a.knob, set.get(a.knob), a.setting, a.value));
    set.set(a.knob, a.value);
  }
  validate_knob_set(set);
  return set;
}

}  // namespace
#endif

std::unique_ptr<MapBackend> make_map_backend(const PipelineConfig& config, DeviceRegistry& devices,
                                             int width, int height) {
  const BackendConfig& choice = config.backend;
  if (choice.map == "cpu") return std::make_unique<CpuMapBackend>(config.map);
  if (choice.map == "opencl") {
#ifdef KF_HAVE_OPENCL
    OpenClMapKnobs knobs;
    knobs.fusion = knobs_for(KernelKind::kFusion, config, devices);
    knobs.raycast = knobs_for(KernelKind::kRaycast, config, devices);
    knobs.combined = knobs_for(KernelKind::kCombined, config, devices);
    return std::make_unique<OpenClMapBackend>(config.map, devices.device(choice.device), knobs,
                                              width, height);
#else
    throw Error("this build has no OpenCL backend (configure with -DKF_WITH_OPENCL=ON)");
#endif
  }
  throw Error(fmt::format("unknown map backend '{}' (cpu, opencl)", choice.map));
}

std::unique_ptr<IcpBackend> make_icp_backend(const PipelineConfig& config, DeviceRegistry& devices,
                                             int width, int height) {
  const BackendConfig& choice = config.backend;
  if (choice.icp == "cpu") return std::make_unique<CpuIcpBackend>();
  if (choice.icp == "opencl") {
#ifdef KF_HAVE_OPENCL
    return std::make_unique<OpenClIcpBackend>(
        devices.device(choice.device), knobs_for(KernelKind::kIcp, config, devices), width, height);
#else
    throw Error("this build has no OpenCL backend (configure with -DKF_WITH_OPENCL=ON)");
#endif
  }
  throw Error(fmt::format("unknown ICP backend '{}' (cpu, opencl)", choice.icp));
}

std::string describe_backends(const PipelineConfig& config, DeviceRegistry& devices) {
  std::string out;
#ifdef KF_HAVE_OPENCL
  const BackendConfig& choice = config.backend;
  if (choice.map == "opencl" || choice.icp == "opencl") {
    const DeviceInfo& d = devices.device(choice.device)->info();
    out += fmt::format("device {} ({} / {}, {}); preset {}; ", d.id(), d.platform_name,
                       d.device_name, d.device_version, effective_preset(choice, devices));
    if (choice.map == "opencl") {
      out += knobs_for(KernelKind::kFusion, config, devices).to_string() + "; ";
      out += (choice.combined ? knobs_for(KernelKind::kCombined, config, devices)
                              : knobs_for(KernelKind::kRaycast, config, devices))
                 .to_string() +
             "; ";
    }
    if (choice.icp == "opencl") out += knobs_for(KernelKind::kIcp, config, devices).to_string();
  }
#endif
  return out;
}

}  // namespace kf
