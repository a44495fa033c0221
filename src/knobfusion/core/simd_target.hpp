#pragma once
// Which vector instruction set the CPU backend's lane code runs on, chosen at run time.
//
// The lane code (fusion, ray casting, ICP, normals, the depth pyramid) is written once with
// Google Highway and compiled for every target below into one binary; HWY_DYNAMIC_DISPATCH
// calls the best one the CPU supports, or the one chosen with select_simd_target (the CLI's
// --simd, or the KF_SIMD environment variable for tests and benchmarks). Every target gives
// the same bits as the scalar reference loops (the shared/ functions one element at a time).
#include <string>
#include <string_view>
#include <vector>

namespace kf {

// Ordered from the least to the most capable.
enum class SimdTarget {
  kScalar,    // the reference: shared/ one element at a time, no lane code
  kBaseline,  // 128-bit: SSE4 on x86-64, NEON (ASIMD) on aarch64
  kAvx2,      // AVX2 + FMA (x86-64)
  kAvx512,    // AVX-512 F/BW/DQ/VL (x86-64)
};

// "scalar", "baseline", "avx2", "avx512".
std::string_view simd_target_name(SimdTarget target);

// The targets this binary holds code for and this CPU can run, least capable first.
std::vector<SimdTarget> supported_simd_targets();

// Runs the lane code on `name` ("auto": the best supported target) from now on. Throws
// kf::Error naming the value when it is unknown or this CPU cannot run it.
void select_simd_target(std::string_view name);

// The target the lane code runs on. Until select_simd_target is called, the first call reads
// KF_SIMD from the environment (unset or empty: auto).
SimdTarget active_simd_target();

// E.g. "avx2 (Highway AVX2)": for report.json and `knobfusion info`.
std::string active_simd_description();

// Call before HWY_DYNAMIC_DISPATCH: applies KF_SIMD if nothing was selected yet. Returns true
// when the scalar reference loops are to run instead of the lane code.
bool simd_use_scalar();

}  // namespace kf
