#pragma once
// Subcommands whose work lives in python/knobfusion (analyze, dse) run it through this:
// the process is replaced by the build's venv Python running `python -m MODULE ARGS...`, so
// every argument and the exit status pass through unchanged.
#include <string>
#include <vector>

namespace kf::cli {

// $KF_PYTHON at run time, else the interpreter configured at build time (KF_PYTHON).
std::string python_interpreter();

// Never returns: execs `python -m module args...` with python/ first on PYTHONPATH, or
// throws kf::Error naming `command` when the interpreter is missing or cannot be run.
[[noreturn]] void exec_python_module(const std::string& command, const std::string& module,
                                     const std::vector<std::string>& args);

}  // namespace kf::cli
