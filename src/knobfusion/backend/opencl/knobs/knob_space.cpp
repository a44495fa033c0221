#include "knobfusion/backend/opencl/knobs/knob_space.hpp"

#include <fmt/format.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

const std::map<std::string, std::string>& embedded_knob_spaces();  // cmake/embed_files.cmake

namespace {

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
struct Clause {
  std::vector<std::pair<std::string, std::vector<int>>> when, require;
};

bool in(const KnobSet& k, const std::pair<std::string, std::vector<int>>& c) {
  const int v = k.get(c.first);
  for (int x : c.second)
    if (x == v) return true;
  return false;
}

std::vector<std::pair<std::string, std::vector<int>>> conditions(const nlohmann::json& j) {
  std::vector<std::pair<std::string, std::vector<int>>> out;
  for (const auto& [name, values] : j.items())
    out.emplace_back(name, values.get<std::vector<int>>());
  return out;
}

KnobSpace load_space(KernelKind kind) {
  const std::string text = space_file_text(kind);
  KnobSpace s{kind, {}, {}};
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    for (const nlohmann::json& k : doc.at("knobs")) {
      KnobDef d;
      d.name = k.at("name").get<std::string>();
      d.paper_name = k.value("paper_name", "");
      d.csv_column = k.value("csv_column", "");
      d.values = k.at("values").get<std::vector<int>>();
      d.default_value = k.at("default").get<int>();
      d.labels = k.value("labels", std::vector<std::string>{});
      d.help = k.value("help", "");
      d.fpga_only = k.value("fpga_only", false);
      s.knobs.push_back(std::move(d));
    }
    for (const nlohmann::json& r : doc.at("rules")) {
      std::vector<Clause> clauses;
      for (const nlohmann::json& c : r.at("all_of"))
        clauses.push_back({conditions(c.at("when")), conditions(c.at("require"))});
      s.rules.push_back({r.at("id").get<std::string>(), r.at("text").get<std::string>(),
                         [clauses](const KnobSet& k) {
                           for (const Clause& c : clauses) {
                             bool applies = true, met = true;
                             for (const auto& w : c.when) applies = applies && in(k, w);
                             for (const auto& q : c.require) met = met && in(k, q);
                             if (applies && !met) return false;
                           }
                           return true;
                         }});
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("knob space file of {}: {}", kernel_kind_name(kind), e.what()));
  }
  return s;
}

}  // namespace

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
  static const KnobSpace fusion = load_space(KernelKind::kFusion),
                         raycast = load_space(KernelKind::kRaycast),
                         combined = load_space(KernelKind::kCombined),
                         icp = load_space(KernelKind::kIcp);
  switch (kind) {
    case KernelKind::kFusion:
      return fusion;
    case KernelKind::kRaycast:
      return raycast;
    case KernelKind::kCombined:
      return combined;
    case KernelKind::kIcp:
      return icp;
  }
  return fusion;
}

}  // namespace kf
