#pragma once
// --simd for the commands that run the pipeline: which vector target the CPU backend's lane
// code runs on (core/simd_target.hpp). Not given: KF_SIMD, else the best one this CPU runs.
#include <CLI/CLI.hpp>
#include <string>

namespace kf::cli {

void add_simd_option(CLI::App* sub, std::string& simd);

// Selects `simd` when it was given; throws kf::Error naming it when this CPU cannot run it.
void apply_simd_option(const std::string& simd);

}  // namespace kf::cli
