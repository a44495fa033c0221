#include "knobfusion/backend/opencl/knobs/knob_space.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <utility>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

const std::map<std::string, std::string>& embedded_knob_spaces();  // cmake/embed_files.cmake

namespace {

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

// The space files (knobs/spaces/<kernel>.json, embedded at build time).
std::string space_file_text(KernelKind kind) {
  const std::string path =
      fmt::format("knobfusion/backend/opencl/knobs/spaces/{}.json", kernel_kind_name(kind));
  const auto& files = embedded_knob_spaces();
  const auto it = files.find(path);
  if (it == files.end()) throw Error(fmt::format("knob space file {} is not embedded", path));
  return it->second;
}

// A clause holds when the set is outside one of its "when" lists or inside all "require" ones.
bool in(const KnobSet& k, const KnobCondition& c) {
  const int v = k.get(c.first);
  return std::find(c.second.begin(), c.second.end(), v) != c.second.end();
}

std::vector<KnobCondition> conditions(const nlohmann::json& j) {
  std::vector<KnobCondition> out;
  for (const auto& [name, values] : j.items())
    out.emplace_back(name, values.get<std::vector<int>>());
  return out;
}

KnobDef knob_def(const nlohmann::json& k, KnobDef d) {
  d.name = k.value("name", d.name);
  d.paper_name = k.value("paper_name", d.paper_name);
  d.csv_column = k.value("csv_column", d.csv_column);
  if (k.contains("values")) d.values = k.at("values").get<std::vector<int>>();
  d.default_value = k.value("default", d.default_value);
  d.labels = k.value("labels", d.labels);
  d.help = k.value("help", d.help);
  d.fpga_only = k.value("fpga_only", d.fpga_only);
  if (d.name.empty() || d.values.empty())
    throw Error(fmt::format("a knob needs a name and values: {}", k.dump()));
  if (d.define.empty()) d.define = "KF_" + upper(d.name);
  return d;
}

std::vector<KnobRule> own_rules(const nlohmann::json& doc) {
  std::vector<KnobRule> rules;
  for (const nlohmann::json& r : doc.at("rules")) {
    KnobRule rule{r.at("id").get<std::string>(), r.at("text").get<std::string>(), {}, {}};
    for (const nlohmann::json& c : r.at("all_of"))
      rule.all_of.push_back({conditions(c.at("when")), conditions(c.at("require")), false});
    rules.push_back(std::move(rule));
  }
  return rules;
}

// A parent's rule on the child's names; a condition on a knob the child fixed is decided here.
std::optional<KnobRule> inherited_rule(const KnobRule& parent, const std::string& parent_kernel,
                                       const std::map<std::string, std::string>& renamed,
                                       const std::map<std::string, int>& fixed) {
  std::string text = parent.text;
  for (const auto& [from, to] : renamed)
    if (from != to) text = std::regex_replace(text, std::regex("\\b" + from + "\\b"), to);
  KnobRule rule{parent.id, text, {}, parent_kernel};
  for (const KnobClause& c : parent.all_of) {
    KnobClause out;
    bool can_apply = true;
    for (const KnobCondition& w : c.when) {
      if (const auto f = fixed.find(w.first); f != fixed.end()) {
        can_apply = can_apply && std::count(w.second.begin(), w.second.end(), f->second) > 0;
      } else {
        out.when.emplace_back(renamed.at(w.first), w.second);
      }
    }
    if (!can_apply) continue;
    for (const KnobCondition& q : c.require) {
      if (const auto f = fixed.find(q.first); f != fixed.end()) {
        out.never = out.never || std::count(q.second.begin(), q.second.end(), f->second) == 0;
      } else {
        out.require.emplace_back(renamed.at(q.first), q.second);
      }
    }
    if (out.never && out.when.empty())
      throw Error(
          fmt::format("inherited rule {} forbids every set with the fixed knobs", parent.id));
    rule.all_of.push_back(std::move(out));
  }
  if (rule.all_of.empty()) return std::nullopt;  // no set of the child can break it
  return rule;
}

// "inherits": the parent's knobs (under the names and overrides of the entries that name them
// with "inherit", then the rest in the parent's order), those held at one value, and the
// parent's rules on the child's names but those listed as replaced.
void inherit(const nlohmann::json& doc, const KnobSpace& parent, KnobSpace& s) {
  const nlohmann::json& inherits = doc.at("inherits");
  s.inherits = kernel_kind_name(parent.kind);
  std::map<std::string, int> fixed;
  const nlohmann::json fixed_values = inherits.value("fixed", nlohmann::json::object());
  for (const auto& [name, value] : fixed_values.items()) {
    const KnobDef* def = parent.find(name);
    if (!def) throw Error(fmt::format("fixes '{}', not a knob of {}", name, s.inherits));
    fixed[def->name] = value.get<int>();
    s.fixed.push_back({def->name, def->define, value.get<int>(), def->fpga_only});
  }
  std::map<std::string, std::string> renamed;  // parent name -> child name
  for (const nlohmann::json& k : doc.at("knobs")) {
    if (!k.contains("inherit")) {
      s.knobs.push_back(knob_def(k, {}));
      continue;
    }
    const KnobDef* def = parent.find(k.at("inherit").get<std::string>());
    if (!def) throw Error(fmt::format("inherits '{}', not a knob of {}", k.dump(), s.inherits));
    KnobDef d = knob_def(k, *def);
    d.inherited_from = def->name;
    renamed[def->name] = d.name;
    s.knobs.push_back(std::move(d));
  }
  for (const KnobDef& def : parent.knobs)
    if (!renamed.count(def.name) && !fixed.count(def.name)) {
      KnobDef d = def;
      d.inherited_from = def.name;
      renamed[def.name] = d.name;
      s.knobs.push_back(std::move(d));
    }
  const nlohmann::json replaced = inherits.value("rules_replaced", nlohmann::json::object());
  for (const auto& [id, why] : replaced.items()) {
    if (std::none_of(parent.rules.begin(), parent.rules.end(),
                     [&](const KnobRule& r) { return r.id == id; }))
      throw Error(fmt::format("replaces rule {}, not a rule of {}", id, s.inherits));
    s.replaced_rules.emplace_back(id, why.get<std::string>());
  }
  for (const KnobRule& r : parent.rules)
    if (!replaced.contains(r.id))
      if (auto rule = inherited_rule(r, s.inherits, renamed, fixed)) s.rules.push_back(*rule);
}

// The spaces load in all_kernel_kinds() order, so a parent must come before its children.
const KnobSpace& parent_space(const nlohmann::json& doc, const std::vector<KnobSpace>& loaded) {
  const KernelKind kind = parse_kernel_kind(doc.at("inherits").at("kernel").get<std::string>());
  for (const KnobSpace& s : loaded)
    if (s.kind == kind) return s;
  throw Error(fmt::format("inherits {}, which is not loaded before it", kernel_kind_name(kind)));
}

KnobSpace load_space(KernelKind kind, const std::vector<KnobSpace>& loaded) {
  const std::string text = space_file_text(kind);
  KnobSpace s{kind, {}, {}, {}, {}, {}};
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.contains("inherits")) {
      inherit(doc, parent_space(doc, loaded), s);
    } else {
      for (const nlohmann::json& k : doc.at("knobs")) s.knobs.push_back(knob_def(k, {}));
    }
    for (KnobRule& r : own_rules(doc)) s.rules.push_back(std::move(r));
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("knob space file of {}: {}", kernel_kind_name(kind), e.what()));
  } catch (const Error& e) {
    throw Error(fmt::format("knob space file of {}: {}", kernel_kind_name(kind), e.what()));
  }
  return s;
}

}  // namespace

bool KnobRule::holds(const KnobSet& set) const {
  for (const KnobClause& c : all_of) {
    bool applies = true, met = !c.never;
    for (const KnobCondition& w : c.when) applies = applies && in(set, w);
    for (const KnobCondition& q : c.require) met = met && in(set, q);
    if (applies && !met) return false;
  }
  return true;
}

const char* kernel_kind_name(KernelKind kind) {
  switch (kind) {
    case KernelKind::kFusion:
      return "fusion";
    case KernelKind::kRaycast:
      return "raycast";
    case KernelKind::kCombined:
      return "combined";
    case KernelKind::kIcp:
      return "icp";
  }
  return "?";
}

KernelKind parse_kernel_kind(const std::string& name) {
  for (KernelKind k : all_kernel_kinds())
    if (name == kernel_kind_name(k)) return k;
  if (name == "depth_fusion") return KernelKind::kFusion;
  if (name == "raycasting") return KernelKind::kRaycast;
  throw Error(fmt::format("unknown kernel '{}' (fusion, raycast, combined, icp)", name));
}

std::vector<KernelKind> all_kernel_kinds() {
  return {KernelKind::kFusion, KernelKind::kRaycast, KernelKind::kCombined, KernelKind::kIcp};
}

const KnobDef* KnobSpace::find(const std::string& name) const {
  for (const KnobDef& k : knobs)
    if (k.name == name || (!k.paper_name.empty() && k.paper_name == name) ||
        (!k.csv_column.empty() && k.csv_column == name))
      return &k;
  return nullptr;
}

std::size_t KnobSpace::product_size() const {
  std::size_t n = 1;
  for (const KnobDef& k : knobs) n *= k.values.size();
  return n;
}

const KnobSpace& knob_space(KernelKind kind) {
  static const std::vector<KnobSpace> spaces = [] {
    std::vector<KnobSpace> out;
    for (KernelKind k : all_kernel_kinds()) out.push_back(load_space(k, out));
    return out;
  }();
  for (const KnobSpace& s : spaces)
    if (s.kind == kind) return s;
  throw Error(fmt::format("no knob space for kernel {}", kernel_kind_name(kind)));
}

}  // namespace kf
