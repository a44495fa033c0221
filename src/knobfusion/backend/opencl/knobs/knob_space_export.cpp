#include "knobfusion/backend/opencl/knobs/knob_space_export.hpp"

#include <fmt/format.h>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {
namespace {

nlohmann::json conditions_json(const std::vector<KnobCondition>& conditions) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, values] : conditions) j[name] = values;
  return j;
}

std::string values_text(const KnobDef& k, const char* separator) {
  std::string s;
  for (std::size_t i = 0; i < k.values.size(); ++i)
    s += fmt::format("{}{}{}", i ? separator : "", k.values[i],
                     i < k.labels.size() ? "=" + k.labels[i] : std::string());
  return s;
}

std::string counts_text(KernelKind kind) {
  return fmt::format("{} ({} combinations, {} valid)", kernel_kind_name(kind),
                     knob_space(kind).product_size(), enumerate_knob_sets(kind, true).size());
}

std::string fixed_text(const KnobSpace& space) {
  std::string s;
  for (const FixedKnob& f : space.fixed)
    s += fmt::format("{}{} = {}", s.empty() ? "" : ", ", f.name, f.value);
  return s;
}

}  // namespace

nlohmann::json knob_space_json(KernelKind kind) {
  const KnobSpace& space = knob_space(kind);
  nlohmann::json j;
  j["kernel"] = kernel_kind_name(kind);
  j["inherits"] = space.inherits;
  for (const FixedKnob& f : space.fixed)
    j["fixed"].push_back({{"name", f.name}, {"define", f.define}, {"value", f.value}});
  for (const KnobDef& k : space.knobs)
    j["knobs"].push_back({{"name", k.name},
                          {"paper_name", k.paper_name},
                          {"csv_column", k.csv_column},
                          {"values", k.values},
                          {"labels", k.labels},
                          {"default", k.default_value},
                          {"fpga_only", k.fpga_only},
                          {"help", k.help},
                          {"define", k.define},
                          {"inherited_from", k.inherited_from}});
  for (const KnobRule& r : space.rules) {
    nlohmann::json all_of = nlohmann::json::array();
    for (const KnobClause& c : r.all_of)
      all_of.push_back({{"when", conditions_json(c.when)},
                        {"require", conditions_json(c.require)},
                        {"never", c.never}});
    j["rules"].push_back(
        {{"id", r.id}, {"text", r.text}, {"all_of", all_of}, {"inherited_from", r.inherited_from}});
  }
  for (const auto& [id, why] : space.replaced_rules)
    j["replaced_rules"].push_back({{"id", id}, {"why", why}});
  j["combinations"] = space.product_size();
  j["valid"] = enumerate_knob_sets(kind, true).size();
  return j;
}

std::string knob_space_text(KernelKind kind) {
  const KnobSpace& space = knob_space(kind);
  std::string s = counts_text(kind) + "\n";
  if (!space.inherits.empty())
    s += fmt::format("  inherits {} (fixed: {})\n", space.inherits, fixed_text(space));
  for (const KnobDef& k : space.knobs)
    s += fmt::format("  {:<22} [{}] default {}{}  {}{}\n", k.name, values_text(k, " "),
                     k.default_value, k.paper_name.empty() ? "" : " (paper: " + k.paper_name + ")",
                     k.help, k.fpga_only ? " [FPGA only]" : "");
  for (const KnobRule& r : space.rules)
    s += fmt::format("  rule {}{}: {}\n", r.id,
                     r.inherited_from.empty() ? "" : " (" + r.inherited_from + ")", r.text);
  return s;
}

std::string knob_space_markdown(KernelKind kind) {
  const KnobSpace& space = knob_space(kind);
  std::string s = fmt::format("### {}\n\n", counts_text(kind));
  if (!space.inherits.empty())
    s += fmt::format(
        "Inherits the knobs and rules of {} (`inherits` in its space file); holds {} fixed.\n\n",
        space.inherits, fixed_text(space));
  s += "| knob | -D | paper (CSV column) | values | default | meaning |\n";
  s += "|---|---|---|---|---|---|\n";
  for (const KnobDef& k : space.knobs) {
    const std::string paper =
        k.paper_name.empty() ? "ours" : fmt::format("{} (`{}`)", k.paper_name, k.csv_column);
    std::string meaning = k.help;
    if (k.fpga_only) meaning += " (FPGA attribute only)";
    if (!k.inherited_from.empty() && k.inherited_from != k.name)
      meaning += fmt::format(" ({}'s `{}`)", space.inherits, k.inherited_from);
    s += fmt::format("| `{}` | `{}` | {} | {} | {} | {} |\n", k.name, k.define, paper,
                     values_text(k, " "), k.default_value, meaning);
  }
  s += "\nRules:";
  for (std::size_t i = 0; i < space.rules.size(); ++i) {
    const KnobRule& r = space.rules[i];
    s += fmt::format("{} **{}**{} {}", i ? ";" : "", r.id,
                     r.inherited_from.empty() ? "" : " (" + r.inherited_from + ")", r.text);
  }
  s += ".\n";
  for (const auto& [id, why] : space.replaced_rules)
    s += fmt::format("\n{}'s **{}** does not apply: {}.\n", space.inherits, id, why);
  return s;
}

std::string with_generated_knob_tables(const std::string& doc, const std::string& doc_name) {
  const std::string begin =
      "<!-- generated by `knobfusion knobs list --markdown --into docs/knobs.md` -->\n";
  const std::string end = "<!-- end of generated knob tables -->\n";
  const std::size_t b = doc.find(begin), e = doc.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b)
    throw Error(fmt::format("{}: lacks the lines {} and {} around the knob tables", doc_name,
                            begin.substr(0, begin.size() - 1), end.substr(0, end.size() - 1)));
  std::string tables;
  for (KernelKind kind : all_kernel_kinds()) {
    if (!tables.empty()) tables += '\n';
    tables += knob_space_markdown(kind);
  }
  return doc.substr(0, b + begin.size()) + tables + doc.substr(e);
}

}  // namespace kf
