// The knob space files are the one source of the knobs: the kernels carry no defaults of their
// own, read no knob macro the host does not pass, and docs/knobs.md's tables are generated.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "knobfusion/backend/opencl/knobs/knob_space_export.hpp"
#include "knobfusion/backend/opencl/program_cache.hpp"

namespace kf {
namespace {

// What the host passes besides the knobs (opencl_map_backend.cpp, KnobSet::cl_defines).
const std::set<std::string> kHostDefines = {"KF_WIDTH", "KF_HEIGHT", "KF_WITH_COLOR",
                                            "KF_INTEL_FPGA"};

std::string kernel_file(KernelKind kind) {
  return std::string(kernel_kind_name(kind)) + ".cl";
}

std::set<std::string> space_defines(KernelKind kind) {
  std::set<std::string> out;
  for (const KnobDef& k : knob_space(kind).knobs) out.insert(k.define);
  for (const FixedKnob& f : knob_space(kind).fixed) out.insert(f.define);
  return out;
}

std::set<std::string> matches(const std::string& text, const std::regex& re, int group) {
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out.insert((*it)[group].str());
  return out;
}

TEST(KnobSpaceSources, KernelsDefineNoKnobDefaults) {
  const std::regex defined(R"(#\s*(?:define|ifndef|ifdef)\s+(KF_[A-Z0-9_]+))");
  const std::regex if_defined(R"(defined\s*\(?\s*(KF_[A-Z0-9_]+))");
  for (KernelKind kind : all_kernel_kinds()) {
    const std::string source = assemble_kernel_source(kernel_file(kind));
    std::set<std::string> touched = matches(source, defined, 1);
    for (const std::string& m : matches(source, if_defined, 1)) touched.insert(m);
    for (const std::string& d : space_defines(kind))
      EXPECT_EQ(touched.count(d), 0u)
          << kernel_file(kind) << " defines or tests " << d << ", which its knob space file passes";
  }
}

TEST(KnobSpaceSources, KernelsReadOnlyPassedKnobsAndEveryKnobIsRead) {
  const std::regex condition(R"(#\s*(?:if|elif)\b([^\n]*))");
  const std::regex macro(R"(KF_[A-Z0-9_]+)");
  const std::regex defined(R"(#\s*define\s+(KF_[A-Z0-9_]+))");
  for (KernelKind kind : all_kernel_kinds()) {
    const std::string source = assemble_kernel_source(kernel_file(kind));
    const std::set<std::string> passed = space_defines(kind);
    const std::set<std::string> local = matches(source, defined, 1);
    for (auto it = std::sregex_iterator(source.begin(), source.end(), condition);
         it != std::sregex_iterator(); ++it) {
      const std::string line = (*it)[1].str();
      for (const std::string& m : matches(line, macro, 0))
        EXPECT_TRUE(passed.count(m) || local.count(m) || kHostDefines.count(m))
            << kernel_file(kind) << " tests " << m << " (\"" << line
            << "\"), which neither its knob space, the host nor the source defines: it would "
               "read as 0";
    }
    const std::set<std::string> used = matches(source, macro, 0);
    for (const KnobDef& k : knob_space(kind).knobs)
      EXPECT_EQ(used.count(k.define), 1u)
          << kernel_file(kind) << " never reads knob " << k.name << " (" << k.define << ")";
  }
}

TEST(KnobSpaceSources, DocsTablesAreGenerated) {
  std::ifstream in(std::string(KF_SOURCE_DIR) + "/docs/knobs.md");
  ASSERT_TRUE(in) << "cannot read docs/knobs.md";
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string doc = buffer.str();
  EXPECT_TRUE(with_generated_knob_tables(doc, "docs/knobs.md") == doc)
      << "docs/knobs.md's knob tables differ from the space files: run "
         "`knobfusion knobs list --markdown --into docs/knobs.md`";
}

}  // namespace
}  // namespace kf
