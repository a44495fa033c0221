#include "knobfusion/backend/opencl/knobs/knob_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "knobfusion/backend/opencl/cl_device.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

std::string allowed_values(const KnobDef& def) {
  std::string s;
  for (std::size_t i = 0; i < def.values.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(def.values[i]);
    if (i < def.labels.size()) s += " (" + def.labels[i] + ")";
  }
  return s;
}

const KnobDef& require_knob(KernelKind kind, const std::string& name) {
  const KnobDef* def = knob_space(kind).find(name);
  if (def == nullptr) {
    std::string known;
    for (const KnobDef& k : knob_space(kind).knobs) known += (known.empty() ? "" : ", ") + k.name;
    throw Error(
        fmt::format("{} kernel has no knob '{}' (knobs: {})", kernel_kind_name(kind), name, known));
  }
  return *def;
}

int parse_value(const KnobDef& def, const std::string& text) {
  for (std::size_t i = 0; i < def.labels.size() && i < def.values.size(); ++i)
    if (def.labels[i] == text) return def.values[i];
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw Error(fmt::format("knob {}: '{}' is not one of {}", def.name, text, allowed_values(def)));
  return v;
}

}  // namespace

KnobSet::KnobSet(KernelKind kind) : kind_(kind) {
  for (const KnobDef& k : knob_space(kind).knobs) values_[k.name] = k.default_value;
}

int KnobSet::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  return values_.at(require_knob(kind_, name).name);
}

void KnobSet::set(const std::string& name, int value) {
  const KnobDef& def = require_knob(kind_, name);
  if (std::find(def.values.begin(), def.values.end(), value) == def.values.end())
    throw Error(fmt::format("knob {} = {} is not allowed (values: {})", def.name, value,
                            allowed_values(def)));
  values_[def.name] = value;
}

std::string KnobSet::to_string() const {
  std::string s = std::string(kernel_kind_name(kind_)) + ":";
  bool first = true;
  for (const KnobDef& def : knob_space(kind_).knobs) {
    const int v = values_.at(def.name);
    std::string text = std::to_string(v);
    const auto it = std::find(def.values.begin(), def.values.end(), v);
    const std::size_t index = static_cast<std::size_t>(it - def.values.begin());
    if (index < def.labels.size()) text = def.labels[index];
    s += (first ? "" : ",") + def.name + "=" + text;
    first = false;
  }
  return s;
}

std::uint64_t KnobSet::hash() const {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  for (unsigned char c : to_string()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string KnobSet::hash_hex() const {
  return fmt::format("{:016x}", hash());
}

nlohmann::json KnobSet::to_json() const {
  nlohmann::json j;
  j["kernel"] = kernel_kind_name(kind_);
  for (const auto& [k, v] : values_) j["knobs"][k] = v;
  return j;
}

std::string KnobSet::cl_defines(bool intel_fpga) const {
  std::string s;
  // FPGA-only knobs change nothing elsewhere (the kernels read them only under KF_FPGA): left
  // out, sets that differ only in them share one build (ProgramCache keys on these options).
  const KnobSpace& space = knob_space(kind_);
  for (const KnobDef& def : space.knobs)
    if (intel_fpga || !def.fpga_only)
      s += fmt::format("-D{}={} ", def.define, values_.at(def.name));
  for (const FixedKnob& f : space.fixed)
    if (intel_fpga || !f.fpga_only) s += fmt::format("-D{}={} ", f.define, f.value);
  if (intel_fpga) s += "-DKF_INTEL_FPGA=1 ";
  return s;
}

KnobSet KnobSet::from_json(KernelKind kind, const nlohmann::json& j) {
  return from_json_onto(KnobSet(kind), j);
}

KnobSet KnobSet::from_json_onto(const KnobSet& base, const nlohmann::json& j) {
  const KernelKind kind = base.kind();
  KnobSet set = base;
  const nlohmann::json& knobs = j.contains("knobs") ? j.at("knobs") : j;
  if (j.contains("kernel") && j.at("kernel").get<std::string>() != kernel_kind_name(kind))
    throw Error(fmt::format("knob file is for kernel '{}', not '{}'",
                            j.at("kernel").get<std::string>(), kernel_kind_name(kind)));
  for (const auto& [name, value] : knobs.items()) {
    if (value.is_number_integer())
      set.set(name, value.get<int>());
    else if (value.is_string())
      set.set(name, parse_value(require_knob(kind, name), value.get<std::string>()));
    else
      throw Error(fmt::format("knob {}: value must be a number or a label", name));
  }
  return set;
}

KnobSet KnobSet::parse(KernelKind kind, const std::string& text) {
  return parse_onto(KnobSet(kind), text);
}

KnobSet KnobSet::parse_onto(const KnobSet& base, const std::string& text) {
  const KernelKind kind = base.kind();
  if (!text.empty() && text[0] == '@') {
    const std::string path = text.substr(1);
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open knob file");
    try {
      return from_json_onto(base, nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, fmt::format("not a knob set ({})", e.what()));
    }
  }
  std::string body = text;
  if (const auto colon = body.find(':'); colon != std::string::npos) {
    const std::string prefix = body.substr(0, colon);
    if (parse_kernel_kind(prefix) != kind)
      throw Error(fmt::format("knob set '{}' is for kernel '{}', not '{}'", text, prefix,
                              kernel_kind_name(kind)));
    body = body.substr(colon + 1);
  }
  KnobSet set = base;
  std::stringstream items(body);
  for (std::string item; std::getline(items, item, ',');) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw Error(fmt::format("knob set '{}': '{}' is not knob=value", text, item));
    const KnobDef& def = require_knob(kind, item.substr(0, eq));
    set.set(def.name, parse_value(def, item.substr(eq + 1)));
  }
  return set;
}

std::optional<std::string> broken_rule(const KnobSet& set) {
  for (const KnobRule& rule : knob_space(set.kind()).rules)
    if (!rule.holds(set)) return rule.id + ": " + rule.text;
  return std::nullopt;
}

std::optional<std::string> device_objection(const KnobSet& set, const DeviceLimits& limits,
                                            int width, int height) {
  const std::size_t depth_bytes = static_cast<std::size_t>(width) * height * sizeof(float);
  auto local_needed = [&]() -> std::size_t {
    std::size_t bytes = 0;
    if ((set.kind() == KernelKind::kFusion || set.kind() == KernelKind::kCombined) &&
        set.get("depth_local"))
      bytes += depth_bytes;
    if (set.kind() == KernelKind::kCombined && set.get("sdf_local"))
      bytes += static_cast<std::size_t>(width) * height * sizeof(std::uint64_t);
    return bytes;
  };
  const std::size_t local = local_needed();
  if (local > limits.local_mem_bytes)
    return fmt::format("needs {} bytes of local memory, the device has {}", local,
                       limits.local_mem_bytes);
  if (set.kind() == KernelKind::kCombined && set.get("sdf_race") == 0 && !limits.int64_atomics)
    return "sdf_race = 0 (race-free projection map) needs 64-bit atomic min "
           "(cl_khr_int64_extended_atomics)";
  std::size_t wg = 0;
  if (set.kind() == KernelKind::kFusion || set.kind() == KernelKind::kCombined) {
    if (set.get("xyz_loop") == 1) wg = 512;
    if (set.get("entryid_loop") == 1) wg = static_cast<std::size_t>(set.get("entryid_num_wi"));
  } else if (set.kind() == KernelKind::kIcp && set.get("use_wi")) {
    wg = static_cast<std::size_t>(set.get("wg_size"));
  }
  if (wg > limits.max_work_group_size)
    return fmt::format("needs work-groups of {} work-items, the device allows {}", wg,
                       limits.max_work_group_size);
  return std::nullopt;
}

void validate_knob_set(const KnobSet& set) {
  if (const auto broken = broken_rule(set))
    throw Error(fmt::format("invalid knob set {}: breaks {}", set.to_string(), *broken));
}

std::vector<KnobSet> enumerate_knob_sets(KernelKind kind, bool valid_only) {
  const KnobSpace& space = knob_space(kind);
  std::vector<KnobSet> out;
  std::vector<std::size_t> index(space.knobs.size(), 0);
  KnobSet set(kind);
  for (const KnobDef& def : space.knobs) set.set(def.name, def.values[0]);
  while (true) {
    if (!valid_only || !broken_rule(set)) out.push_back(set);
    // Odometer step: only the knobs whose value changes are set again (a space of millions of
    // combinations is walked in seconds; setting every knob of every combination took ~15 s).
    std::size_t i = 0;
    while (i < index.size() && ++index[i] == space.knobs[i].values.size()) {
      index[i] = 0;
      set.set(space.knobs[i].name, space.knobs[i].values[0]);
      ++i;
    }
    if (i == index.size()) break;
    set.set(space.knobs[i].name, space.knobs[i].values[index[i]]);
  }
  return out;
}

std::vector<KnobSet> stratified_knob_sets(KernelKind kind, std::size_t count, std::uint64_t seed) {
  return stratified_sample(enumerate_knob_sets(kind, true), count, seed);
}

std::vector<KnobSet> stratified_sample(std::vector<KnobSet> all, std::size_t count,
                                       std::uint64_t seed) {
  if (all.size() <= count) return all;
  std::mt19937_64 rng(seed);
  std::shuffle(all.begin(), all.end(), rng);
  std::set<std::pair<std::string, int>> uncovered;
  for (const KnobSet& set : all)
    for (const auto& [name, value] : set.values()) uncovered.insert({name, value});
  std::vector<KnobSet> chosen;
  std::vector<bool> used(all.size(), false);
  while (!uncovered.empty() && chosen.size() < count) {
    std::size_t best = 0, best_gain = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (used[i]) continue;
      std::size_t gain = 0;
      for (const auto& kv : all[i].values()) gain += uncovered.count(kv);
      if (gain > best_gain) {
        best_gain = gain;
        best = i;
      }
    }
    if (best_gain == 0) break;
    used[best] = true;
    chosen.push_back(all[best]);
    for (const auto& kv : all[best].values()) uncovered.erase(kv);
  }
  for (std::size_t i = 0; i < all.size() && chosen.size() < count; ++i)
    if (!used[i]) chosen.push_back(all[i]);
  return chosen;
}

}  // namespace kf
