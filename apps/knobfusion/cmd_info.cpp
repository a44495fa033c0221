// `knobfusion info`: what this build contains and where it looks for data.
#include <fmt/format.h>

#include "commands.hpp"
#include "knobfusion/core/data_dir.hpp"
#include "knobfusion/core/simd_target.hpp"

namespace kf::cli {

void add_version_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print the build configuration and the data folder");
  static bool data_dir_only = false;
  cmd->add_flag(
      "--data-dir", data_dir_only,
      "Print only the shared data folder (for scripts: the one place its default is set)");
  cmd->callback([] {
    if (data_dir_only) {
      fmt::print("{}\n", shared_data_dir());
      return;
    }
    fmt::print("knobfusion 0.1.0\n");
    std::string supported;
    for (SimdTarget t : supported_simd_targets())
      supported += (supported.empty() ? "" : ", ") + std::string(simd_target_name(t));
    fmt::print("SIMD target: {}; this CPU runs: {} (choose with --simd or KF_SIMD)\n",
               active_simd_description(), supported);
    fmt::print("shared data folder: {} (override with KF_DATA_DIR)\n", shared_data_dir());
  });
}

}  // namespace kf::cli
