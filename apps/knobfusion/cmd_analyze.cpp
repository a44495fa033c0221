// `knobfusion analyze RESULTS... --out DIR`: the design-space analysis lives in Python
// (python/knobfusion/analysis/analyze.py); this runs it with the build's venv Python.
#include "commands.hpp"
#include "python_module.hpp"

namespace kf::cli {

void add_analyze_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("analyze",
                         "LASSO, Pareto fronts and figures of design-space results (runs python -m "
                         "knobfusion.analysis; `knobfusion analyze --help` shows its options)");
  cmd->prefix_command();  // everything after `analyze` is the Python tool's
  cmd->set_help_flag();   // so that --help reaches it too
  cmd->callback([cmd] { exec_python_module("analyze", "knobfusion.analysis", cmd->remaining()); });
}

}  // namespace kf::cli
