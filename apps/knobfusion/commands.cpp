#include "commands.hpp"

namespace kf::cli {

void add_commands(CLI::App& app) {
  add_run_command(app);
  add_synth_command(app);
  add_knobs_command(app);
  add_devices_command(app);
  add_version_info_command(app);
  add_eval_command(app);
  add_analyze_command(app);
  add_dse_command(app);
  add_serve_command(app);
  add_stream_command(app);
}

}  // namespace kf::cli
