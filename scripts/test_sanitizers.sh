#!/usr/bin/env bash
# Sanitizer check (issue 15): the C++ unit tests of every CPU module (core, io, synth, eval, map,
# cpu_backend on every SIMD target, tracking, pipeline, server) and the map integration tests,
# built with AddressSanitizer + UndefinedBehaviorSanitizer (the `asan` preset of
# CMakePresets.json, into build-asan/) and run; any report fails the run. Only those test
# executables and the libraries they link are built. Not covered: the OpenCL backend (PoCL's
# own allocations would be reported as leaks, and its parity sweeps are far too slow under
# ASan), the SLAM integration tests and the Python tests (whole-sequence runs of the CLI).
#
#   scripts/test_sanitizers.sh          # configures build-asan/ if needed, builds, tests
# Environment: KF_JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${KF_JOBS:-$(nproc)}
t0=$(date +%s)
targets=(test_core test_io test_synth test_eval test_map test_cpu_backend test_tracking
         test_pipeline test_server test_map_integration)
[ -f build-asan/CMakeCache.txt ] || cmake --preset asan >/dev/null
cmake --build build-asan -j"$jobs" --target "${targets[@]}"
t_build=$(($(date +%s) - t0))
# halt_on_error / abort: the first report ends the test with a failure ctest sees.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 1500
echo "test_sanitizers: build ${t_build} s, total $(($(date +%s) - t0)) s"
