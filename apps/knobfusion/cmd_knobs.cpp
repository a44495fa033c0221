// `knobfusion knobs ...` and `knobfusion devices`: the knob spaces as data, presets, validation,
// enumeration and sampling (the DSE's source of designs), and the assembled kernel source for
// offline compilers such as Intel's aoc.
#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "knobfusion/core/error.hpp"

#ifdef KF_HAVE_OPENCL
#include "knobfusion/backend/opencl/cl_device.hpp"
#include "knobfusion/backend/opencl/knobs/knob_space_export.hpp"
#include "knobfusion/backend/opencl/knobs/presets.hpp"
#include "knobfusion/backend/opencl/program_cache.hpp"
#endif

namespace kf::cli {

#ifdef KF_HAVE_OPENCL
void add_knobs_command(CLI::App& app) {
  CLI::App* knobs =
      app.add_subcommand("knobs", "The OpenCL kernels' knob spaces, presets and designs");
  knobs->require_subcommand(1);

  auto kernel = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto markdown = std::make_shared<bool>(false);
  auto into = std::make_shared<std::string>();
  CLI::App* list = knobs->add_subcommand(
      "list", "Print the knobs, their values and the validity rules of a kernel (or all)");
  list->add_option("kernel", *kernel, "fusion, raycast, combined or icp (default: all)");
  list->add_flag("--json", *json, "the space as JSON (what the Python DSE reads)");
  list->add_flag("--markdown", *markdown, "the tables of docs/knobs.md");
  list->add_option("--into", *into,
                   "with --markdown: replace the generated tables of this file (docs/knobs.md)");
  list->callback([kernel, json, markdown, into] {
    if (!into->empty()) {
      if (!*markdown || !kernel->empty())
        throw Error("--into writes every kernel's --markdown tables; give no kernel");
      std::ifstream in(*into);
      if (!in) throw InputError(*into, "cannot open");
      std::stringstream doc;
      doc << in.rdbuf();
      const std::string updated = with_generated_knob_tables(doc.str(), *into);
      std::ofstream out(*into);
      if (!(out << updated)) throw InputError(*into, "cannot write");
      fmt::print("updated the knob tables of {}\n", *into);
      return;
    }
    std::vector<KernelKind> kinds =
        kernel->empty() ? all_kernel_kinds() : std::vector{parse_kernel_kind(*kernel)};
    if (*json) {
      nlohmann::json out = nlohmann::json::array();
      for (KernelKind k : kinds) out.push_back(knob_space_json(k));
      fmt::print("{}\n", out.dump(2));
      return;
    }
    for (std::size_t i = 0; i < kinds.size(); ++i)
      fmt::print("{}{}", *markdown && i ? "\n" : "",
                 *markdown ? knob_space_markdown(kinds[i]) : knob_space_text(kinds[i]));
  });

  CLI::App* presets =
      knobs->add_subcommand("presets", "List the named presets and their knob sets");
  presets->callback([] {
    for (const KnobPreset& p : knob_presets()) {
      fmt::print("{}: {}\n", p.name, p.description);
      for (KernelKind k : all_kernel_kinds()) fmt::print("  {}\n", p.get(k).to_string());
    }
  });

  auto set_text = std::make_shared<std::string>();
  auto device = std::make_shared<std::string>();
  auto size = std::make_shared<std::vector<int>>(std::vector<int>{320, 240});
  CLI::App* validate = knobs->add_subcommand("validate",
                                             "Check a knob set against its rules (and a device's "
                                             "limits with --device); exit 1 when invalid");
  validate->add_option("kernel", *kernel, "fusion, raycast, combined or icp")->required();
  validate->add_option("set", *set_text, "knob=value,... or @file.json")->required();
  validate->add_option("--device", *device, "also check this OpenCL device's limits");
  validate->add_option("--size", *size, "image width and height")->expected(2);
  validate->callback([kernel, set_text, device, size] {
    const KnobSet set = KnobSet::parse(parse_kernel_kind(*kernel), *set_text);
    validate_knob_set(set);
    if (!device->empty()) {
      const auto dev = ClDevice::open(*device);
      if (const auto objection = device_objection(set, dev->limits(), (*size)[0], (*size)[1]))
        throw Error(fmt::format("{} cannot run on {}: {}", set.to_string(), dev->info().device_name,
                                *objection));
    }
    fmt::print("valid: {} (hash {})\n", set.to_string(), set.hash_hex());
  });

  auto sample = std::make_shared<std::size_t>(0);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto all = std::make_shared<bool>(false);
  CLI::App* enumerate = knobs->add_subcommand(
      "enumerate", "Print knob sets one per line: all valid ones, or a stratified sample");
  enumerate->add_option("kernel", *kernel, "fusion, raycast, combined or icp")->required();
  enumerate->add_option("--sample", *sample,
                        "a stratified sample of this many valid sets (0 = all)");
  enumerate->add_option("--seed", *seed, "seed of the sample");
  enumerate->add_flag("--include-invalid", *all, "every combination, valid or not");
  enumerate->callback([kernel, sample, seed, all] {
    const KernelKind kind = parse_kernel_kind(*kernel);
    const std::vector<KnobSet> sets =
        *sample > 0 ? stratified_knob_sets(kind, *sample, *seed) : enumerate_knob_sets(kind, !*all);
    for (const KnobSet& s : sets) fmt::print("{}\n", s.to_string());
  });

  auto fpga = std::make_shared<bool>(false);
  CLI::App* source = knobs->add_subcommand("source",
                                           "Print a kernel's OpenCL source with the knob set's "
                                           "#defines, ready for an offline compiler (e.g. aoc)");
  source->add_option("kernel", *kernel, "fusion, raycast, combined or icp")->required();
  source->add_option("set", *set_text, "knob=value,... (default: the defaults)");
  source->add_option("--size", *size, "image width and height (HardcodeSize, DepthLocal)")
      ->expected(2);
  source->add_flag("--fpga", *fpga,
                   "emit the Intel FPGA attributes (untested here: no FPGA toolchain)");
  source->callback([kernel, set_text, size, fpga] {
    const KernelKind kind = parse_kernel_kind(*kernel);
    const KnobSet set = KnobSet::parse(kind, *set_text);
    validate_knob_set(set);
    fmt::print("/* {} */\n", set.to_string());
    fmt::print("#define KF_WIDTH {}\n#define KF_HEIGHT {}\n#define KF_WITH_COLOR 0\n", (*size)[0],
               (*size)[1]);
    if (*fpga) fmt::print("#define KF_INTEL_FPGA 1\n");
    for (const auto& [name, value] : set.values()) {
      const KnobDef* def = knob_space(kind).find(name);
      if (def->fpga_only && !*fpga) continue;
      std::string upper = name;
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      fmt::print("#define KF_{} {}\n", upper, value);
    }
    const char* file = kind == KernelKind::kFusion     ? "fusion.cl"
                       : kind == KernelKind::kRaycast  ? "raycast.cl"
                       : kind == KernelKind::kCombined ? "combined.cl"
                                                       : "icp.cl";
    fmt::print("{}", assemble_kernel_source(file));
  });
}

void add_devices_command(CLI::App& app) {
  CLI::App* devices =
      app.add_subcommand("devices", "List the OpenCL platforms and devices (ids for --device)");
  devices->callback([] {
    const auto list = list_opencl_devices();
    if (list.empty())
      throw Error(
          "no OpenCL platform or device is installed (on Debian: apt-get install pocl-opencl-icd)");
    for (const DeviceInfo& d : list)
      fmt::print(
          "{}  {} / {} ({}, {} compute units, {} MiB, local {} KiB, max work-group {}, 64-bit "
          "atomic min: {})\n",
          d.id(), d.platform_name, d.device_name, d.type, d.compute_units, d.global_mem_bytes >> 20,
          d.limits.local_mem_bytes >> 10, d.limits.max_work_group_size,
          d.limits.int64_atomics ? "yes" : "no");
  });
}
#else
void add_knobs_command(CLI::App& app) {
  app.add_subcommand("knobs", "(this build has no OpenCL backend)")->callback([] {
    throw Error("this build has no OpenCL backend (configure with -DKF_WITH_OPENCL=ON)");
  });
}
void add_devices_command(CLI::App& app) {
  app.add_subcommand("devices", "(this build has no OpenCL backend)")->callback([] {
    throw Error("this build has no OpenCL backend (configure with -DKF_WITH_OPENCL=ON)");
  });
}
#endif

}  // namespace kf::cli
