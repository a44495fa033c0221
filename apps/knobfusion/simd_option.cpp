#include "simd_option.hpp"

#include "knobfusion/core/simd_target.hpp"

namespace kf::cli {

void add_simd_option(CLI::App* sub, std::string& simd) {
  sub->add_option("--simd", simd,
                  "vector target of the CPU backend: auto, avx512, avx2, baseline (SSE4 / NEON) "
                  "or scalar (the reference loops); default: KF_SIMD, else auto")
      ->check(CLI::IsMember({"auto", "avx512", "avx2", "baseline", "scalar"}));
}

void apply_simd_option(const std::string& simd) {
  if (!simd.empty()) select_simd_target(simd);
}

}  // namespace kf::cli
