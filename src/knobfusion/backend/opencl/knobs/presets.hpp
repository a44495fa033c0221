#pragma once
// Named knob presets: one knob set per kernel, for a kind of device or from the paper.
#include <map>
#include <string>
#include <vector>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"

namespace kf {

struct KnobPreset {
  std::string name;
  std::string description;
  KnobSet fusion{KernelKind::kFusion}, raycast{KernelKind::kRaycast},
      combined{KernelKind::kCombined}, icp{KernelKind::kIcp};
  const KnobSet& get(KernelKind kind) const;
  // The knobs the preset names for a kernel ("knob=value,..."; the others are at their
  // defaults).
  const std::string& text(KernelKind kind) const;
  std::map<KernelKind, std::string> texts;
};

const std::vector<KnobPreset>& knob_presets();
// Throws kf::Error listing the presets when `name` is none of them.
const KnobPreset& knob_preset(const std::string& name);

}  // namespace kf
