#pragma once
// Each subcommand lives in its own cmd_*.cpp and registers itself on the root app.
#include <CLI/CLI.hpp>

namespace kf::cli {

// Registers every subcommand (commands.cpp lists them).
void add_commands(CLI::App& app);

void add_version_info_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_knobs_command(CLI::App& app);
void add_devices_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_dse_command(CLI::App& app);
void add_serve_command(CLI::App& app);
void add_stream_command(CLI::App& app);

}  // namespace kf::cli
