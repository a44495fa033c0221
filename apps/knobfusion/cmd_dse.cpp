// `knobfusion dse run|spaces|plan|export|status ...`: the design-space exploration driver lives
// in Python (python/knobfusion/dse/); this runs it with the build's venv Python, which in
// turn runs `knobfusion run` once per design.
#include "commands.hpp"
#include "python_module.hpp"

namespace kf::cli {

void add_dse_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "dse",
      "Design-space exploration: measure knob sets (enumeration, random, Latin hypercube, "
      "Optuna NSGA-II/TPE), resumable, several workers through PostgreSQL (runs python -m "
      "knobfusion.dse; `knobfusion dse --help` shows its commands)");
  cmd->prefix_command();  // everything after `dse` is the Python tool's
  cmd->set_help_flag();   // so that --help reaches it too
  cmd->callback([cmd] { exec_python_module("dse", "knobfusion.dse", cmd->remaining()); });
}

}  // namespace kf::cli
