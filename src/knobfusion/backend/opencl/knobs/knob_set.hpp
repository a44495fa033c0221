#pragma once
// One design: a value for every knob of one kernel. Printable, hashable, parseable from the CLI
// ("xyz_loop=wi,cache_voxels=1") or a JSON file, validated, and turned into -D options.
#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "knobfusion/backend/opencl/knobs/knob_space.hpp"

namespace kf {

struct DeviceLimits;

class KnobSet {
 public:
  explicit KnobSet(KernelKind kind);  // every knob at its default

  KernelKind kind() const { return kind_; }
  int get(const std::string& name) const;  // throws kf::Error for an unknown knob
  // Throws kf::Error naming the knob and its allowed values when `value` is not one of them.
  void set(const std::string& name, int value);
  const std::map<std::string, int>& values() const { return values_; }

  // "kernel:knob=value,..." in the space's knob order, values as labels where they have one.
  std::string to_string() const;
  // A stable 64-bit FNV-1a hash of the canonical string (program cache key, design ids).
  std::uint64_t hash() const;
  std::string hash_hex() const;
  nlohmann::json to_json() const;

  // -DKF_<KNOB>=<value> for every knob (FPGA-only knobs only for an FPGA), plus
  // -DKF_INTEL_FPGA=1 when the FPGA attributes are wanted (only for the Intel FPGA compiler).
  std::string cl_defines(bool intel_fpga) const;

  // Parses "knob=value,..." (knob: our name, paper name or CSV column; value: number or
  // label), an optional "kernel:" prefix, or "@file.json". Unset knobs keep their defaults.
  static KnobSet parse(KernelKind kind, const std::string& text);
  // As parse(), but knobs not named in `text` keep their values in `base`.
  static KnobSet parse_onto(const KnobSet& base, const std::string& text);
  static KnobSet from_json(KernelKind kind, const nlohmann::json& j);
  static KnobSet from_json_onto(const KnobSet& base, const nlohmann::json& j);

  bool operator==(const KnobSet& o) const { return kind_ == o.kind_ && values_ == o.values_; }
  bool operator<(const KnobSet& o) const { return to_string() < o.to_string(); }

 private:
  KernelKind kind_;
  std::map<std::string, int> values_;
};

// gtest and logs print a set as its canonical string.
inline void PrintTo(const KnobSet& set, std::ostream* os) {
  *os << set.to_string();
}

// The first rule of the space the set breaks ("F2: ..."), or nullopt.
std::optional<std::string> broken_rule(const KnobSet& set);
// What the device forbids (local memory, work-group size, extensions), or nullopt.
std::optional<std::string> device_objection(const KnobSet& set, const DeviceLimits& limits,
                                            int width, int height);
// Throws kf::Error with the broken rule.
void validate_knob_set(const KnobSet& set);

// Every combination of the space (valid_only: those that break no rule).
std::vector<KnobSet> enumerate_knob_sets(KernelKind kind, bool valid_only);

// `count` valid sets, stratified: first enough sets that every value of every knob that some
// valid set takes appears at least once (greedy cover in a seeded random order), then random
// others; all of them when the space has fewer. Deterministic for a seed.
std::vector<KnobSet> stratified_knob_sets(KernelKind kind, std::size_t count, std::uint64_t seed);
// The same stratified choice of `count` among `sets` (e.g. a part of a space).
std::vector<KnobSet> stratified_sample(std::vector<KnobSet> sets, std::size_t count,
                                       std::uint64_t seed);

}  // namespace kf
