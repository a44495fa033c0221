#!/usr/bin/env bash
# Sanitizer check (issue 15): C++ test folders built with AddressSanitizer +
# UndefinedBehaviorSanitizer (the `asan` preset of CMakePresets.json, into build-asan/) and run;
# any report fails the run. Only those test executables and the libraries they link are built.
# By default every CPU module's unit tests (core, io, synth, eval, map, cpu_backend on every SIMD
# target, tracking, pipeline, server) and the map integration tests; CI runs a subset
# (KF_SANITIZER_DIRS, .ci/run) to stay within its time. Never covered: the OpenCL backend
# (PoCL's own allocations would be reported as leaks, and its parity sweeps are far too slow
# under ASan), the SLAM integration tests and the Python tests (whole-sequence CLI runs).
# The preset alone turns off -Wmaybe-uninitialized: with -fsanitize=address GCC 12 reports it
# inside libstdc++'s <regex> and <functional> (its known false positives under ASan), and the
# Release build keeps the warning on, as an error, for our code.
#
#   scripts/test_sanitizers.sh          # configures build-asan/, builds, tests
# Environment: KF_SANITIZER_DIRS (test folders relative to tests/, space-separated),
#   KF_JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${KF_JOBS:-$(nproc)}
t0=$(date +%s)
dirs=${KF_SANITIZER_DIRS:-unit/core unit/io unit/synth unit/eval unit/map unit/cpu_backend \
unit/tracking unit/pipeline unit/server integration/map}
targets=()
for dir in $dirs; do
  target=$(sed -n 's/.*kf_add_gtest(NAME \([a-z_]*\).*/\1/p' "tests/$dir/CMakeLists.txt" | head -n 1)
  [ -n "$target" ] || { echo "test_sanitizers: no kf_add_gtest in tests/$dir" >&2; exit 2; }
  targets+=("$target")
done
# Only the chosen folders register tests (an unbuilt gtest executable would be a failing one).
cmake --preset asan -DKF_TEST_DIRS="$(echo $dirs | tr ' ' ';')" >/dev/null
cmake --build build-asan -j"$jobs" --target "${targets[@]}"
t_build=$(($(date +%s) - t0))
# The first report ends the test with a failure ctest sees.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 1500 -E '^no_x86_intrinsics'
echo "test_sanitizers: ${targets[*]}: build ${t_build} s, total $(($(date +%s) - t0)) s"
