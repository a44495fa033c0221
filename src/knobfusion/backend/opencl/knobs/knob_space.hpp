#pragma once
// The knobs of each OpenCL kernel as data (supereight's default_parameters, architecture.md
// practice 10): name, the paper's name and CSV column, values, default, meaning, and the
// rules that make a combination invalid. ../shared/docs/knobs.md is the source for the paper's
// spaces; where ours extends one (e.g. parallel block loops in Combined) the docs say so.
#include <string>
#include <utility>
#include <vector>

namespace kf {

enum class KernelKind { kFusion, kRaycast, kCombined, kIcp };

const char* kernel_kind_name(KernelKind kind);          // "fusion", "raycast", "combined", "icp"
KernelKind parse_kernel_kind(const std::string& name);  // throws kf::Error
std::vector<KernelKind> all_kernel_kinds();

struct KnobDef {
  std::string name;        // ours, as in -DKF_<NAME> and the CLI: "xyz_loop"
  std::string paper_name;  // the paper's Table I name: "XyzLoop" (empty: ours only)
  std::string csv_column;  // the paper's CSV column: "knob_xyz_loop" (empty: ours only)
  std::vector<int> values;
  int default_value = 0;
  std::vector<std::string> labels;  // names of the values, same order (may be empty)
  std::string help;
  bool fpga_only = false;      // only changes FPGA attributes; a no-op on CPUs and GPUs
  std::string inherited_from;  // the parent kernel's name of an inherited knob ("cache_voxels")
  std::string define;          // its -D macro: KF_<NAME>, the parent's name when inherited
};

// A knob of the parent kernel that the child holds at one value (Combined: branch_pos = 1).
struct FixedKnob {
  std::string name;    // the parent's name
  std::string define;  // KF_<NAME>
  int value = 0;
  bool fpga_only = false;
};

class KnobSet;

using KnobCondition = std::pair<std::string, std::vector<int>>;  // knob, the values it may take

// Holds when the set is outside one of the "when" conditions or inside every "require" one;
// `never` marks a require that no set meets (a parent's condition on a knob the child fixed).
struct KnobClause {
  std::vector<KnobCondition> when, require;
  bool never = false;
};

struct KnobRule {
  std::string id;    // "F1"
  std::string text;  // what it demands, for error messages and the space files
  std::vector<KnobClause> all_of;
  std::string inherited_from;  // the parent kernel of an inherited rule ("fusion")

  bool holds(const KnobSet& set) const;
};

struct KnobSpace {
  KernelKind kind;
  std::vector<KnobDef> knobs;
  std::vector<KnobRule> rules;
  std::string inherits;          // the parent kernel ("fusion"), empty if none
  std::vector<FixedKnob> fixed;  // the parent's knobs this kernel holds at one value
  std::vector<std::pair<std::string, std::string>> replaced_rules;  // parent rule id, why

  const KnobDef* find(const std::string& name) const;  // ours, paper name or CSV column
  std::size_t product_size() const;                    // all combinations, valid or not
};

const KnobSpace& knob_space(KernelKind kind);

}  // namespace kf
