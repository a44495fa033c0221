#include "python_module.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "knobfusion/core/error.hpp"

#if !defined(KF_PYTHON) || !defined(KF_PYTHON_DIR)
#error "apps/CMakeLists.txt must define KF_PYTHON and KF_PYTHON_DIR"
#endif

namespace kf::cli {

std::string python_interpreter() {
  const char* from_env = std::getenv("KF_PYTHON");
  return (from_env != nullptr && *from_env != '\0') ? from_env : KF_PYTHON;
}

void exec_python_module(const std::string& command, const std::string& module,
                        const std::vector<std::string>& args) {
  const std::string python = python_interpreter();
  if (access(python.c_str(), X_OK) != 0) {
    throw Error(fmt::format(
        "{}: Python interpreter '{}' is missing or not executable ({}); create the venv "
        "with `bash scripts/setup_python.sh` or point KF_PYTHON at a Python with "
        "the packages of pyproject.toml installed",
        command, python, std::strerror(errno)));
  }
  // Our package first, then whatever the caller had on PYTHONPATH.
  std::string python_path = KF_PYTHON_DIR;
  if (const char* old = std::getenv("PYTHONPATH"); old != nullptr && *old != '\0') {
    python_path += std::string(":") + old;
  }
  setenv("PYTHONPATH", python_path.c_str(), 1);

  std::vector<std::string> words = {python, "-m", module};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(python.c_str(), argv.data());
  throw Error(fmt::format("{}: cannot run '{}': {}", command, python, std::strerror(errno)));
}

}  // namespace kf::cli
