#pragma once
// A knob space as others read it: JSON for the Python DSE (`knobfusion knobs list --json`),
// text for people, and the Markdown tables of docs/knobs.md (kept current by a test).
#include <nlohmann/json.hpp>
#include <string>

#include "knobfusion/backend/opencl/knobs/knob_space.hpp"

namespace kf {

nlohmann::json knob_space_json(KernelKind kind);  // knobs, rules with clauses, inheritance
std::string knob_space_text(KernelKind kind);
std::string knob_space_markdown(KernelKind kind);  // one "### kernel" section

// `doc` (docs/knobs.md) with the part between its two marker lines replaced by every kernel's
// tables; throws kf::Error naming `doc_name` if a marker is missing.
std::string with_generated_knob_tables(const std::string& doc, const std::string& doc_name);

}  // namespace kf
