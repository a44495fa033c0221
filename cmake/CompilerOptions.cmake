# Warnings as errors per target (kiss-icp style): every knobfusion target calls this.
function(kf_set_compiler_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter>
    $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<BOOL:${KF_WERROR}>>:-Werror>)
endfunction()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# One binary for every CPU of its architecture: the code outside the lane kernels is compiled
# for a 128-bit baseline (x86-64-v2: SSE4.2, every x86-64 CPU since 2009; aarch64: ASIMD), and
# the lane kernels once per Highway target, chosen at run time (core/simd_target.hpp).
# KF_NATIVE=ON compiles everything for the build machine instead (then only its best target).
if(KF_NATIVE)
  add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  add_compile_options(-march=x86-64-v2)
endif()
# Highway's SSE4 target would also require PCLMUL/AES, which x86-64-v2 lacks and the lane code
# does not use. The targets compiled: SSE4, AVX2, AVX3 (AVX-512) on x86-64; NEON on aarch64
# (SVE is left out: no SVE code path is tested or timed yet).
add_compile_definitions(HWY_DISABLE_PCLMUL_AES
                        "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128)")
# On aarch64 NEON is the baseline and, SVE left out, the only lane target, so Highway has
# nothing to dispatch to at run time. Its ARM run-time dispatch (on with GCC on Linux) is turned
# off (TOOLCHAIN_MISS_SYS_AUXV_H, Highway's own switch) because Highway 1.0.3 (Debian 12) then
# compiles the NEON target under #pragma GCC target("+crypto"), and code the pragma does not
# reach, such as the implicit constructor of a struct of vectors, fails with "inlining failed in
# call to 'always_inline' ...: target specific option mismatch" (fixed in Highway after 1.0.3).
# NEON stays the static target; nothing that runs changes (scripts/test_aarch64.sh checks it).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64|ARM64")
  add_compile_definitions(TOOLCHAIN_MISS_SYS_AUXV_H)
endif()
