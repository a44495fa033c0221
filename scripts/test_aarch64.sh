#!/usr/bin/env bash
# ARM check (issue 14): cross-compiles knobfusion for aarch64 (Debian's g++-aarch64-linux-gnu and
# the arm64 multiarch -dev packages), runs the CPU backend's unit tests (core, cpu_backend, map,
# tracking) under qemu-user once per SIMD target the emulated CPU runs (scalar, baseline = NEON),
# then a 30-frame TUM fr1/xyz run under qemu on the best target (NEON), whose trajectory must
# match the native x86-64 build's (build/knobfusion, from scripts/setup.sh) within KF_ARM_TOL
# metres per position.
#
#   scripts/test_aarch64.sh            # installs what is missing, builds build-aarch64/, tests
# Environment: KF_DATA_DIR (default: the build's, `knobfusion info --data-dir`), KF_ARM_FRAMES (30),
# KF_ARM_TOL (1e-4), KF_JOBS (2). Exits non-zero on any failure; the last line is a summary.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
t_start=$(date +%s)
jobs=${KF_JOBS:-2}
frames=${KF_ARM_FRAMES:-30}
tol=${KF_ARM_TOL:-1e-4}
build=build-aarch64
log() { echo "test_aarch64: $*"; }
elapsed() { echo $(($(date +%s) - t_start)); }

# --- 1. packages --------------------------------------------------------------------------
# The :arm64 -dev packages are Multi-Arch: same, so each must have the very version of its amd64
# twin that scripts/setup.sh installed: apt upgrades the amd64 one alongside where the archive
# has moved on (libc6, libssl-dev, libbrotli-dev did here), which is why they go in one install.
# Header-only, arch-independent packages (Eigen, CLI11, nlohmann-json) are setup.sh's.
host_packages=(g++-aarch64-linux-gnu qemu-user cmake pkg-config python3
               libeigen3-dev libcli11-dev nlohmann-json3-dev)
arm_packages=(libfmt-dev libtbb-dev libhwy-dev libpng-dev libdeflate-dev libjpeg-dev zlib1g-dev
              libgtest-dev libgmock-dev libcpp-httplib-dev)
sudo=""
[ "$(id -u)" -ne 0 ] && sudo=sudo
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  log "adding the arm64 architecture to dpkg"
  $sudo dpkg --add-architecture arm64
  need_update=1
fi
missing=()
for p in "${host_packages[@]}" "${arm_packages[@]/%/:arm64}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})) || [ -n "${need_update:-}" ]; then
  log "installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
qemu=$(command -v qemu-aarch64 || command -v qemu-aarch64-static || true)
[ -n "$qemu" ] || { log "FAIL: no qemu-aarch64 after installing qemu-user" >&2; exit 1; }
# The ARM loader must match the libc it loads: Debian's multiarch libc6:arm64 (pulled in by the
# :arm64 -dev packages) where it is installed, the cross toolchain's otherwise (see the toolchain).
ld_prefix=/usr/aarch64-linux-gnu
[ -e /lib/ld-linux-aarch64.so.1 ] && ld_prefix=/
t_apt=$(elapsed)

# --- 2. cross build -----------------------------------------------------------------------
# Only what is tested: the CLI and four unit test executables (KF_TEST_DIRS keeps the other test
# folders and the Python tests, which need the venv and the native binary, out of this build).
test_dirs="unit/core;unit/cpu_backend;unit/map;unit/tracking"
test_targets=(test_core test_cpu_backend test_map test_tracking)
cmake -S . -B "$build" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/toolchains/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DKF_WITH_OPENCL=OFF -DKF_WITH_OPENNI2=OFF -DKF_BUILD_BENCH=OFF \
  -DKF_BUILD_TESTS=ON \
  -DKF_TEST_DIRS="$test_dirs" -DKF_QEMU_AARCH64="$qemu" -DKF_QEMU_LD_PREFIX="$ld_prefix" >/dev/null
# gtest_discover_tests writes the emulator into each executable's test list when it links: a
# list made with another qemu or -L root (an older configure) is dropped with its executable,
# which then relinks and lists its tests again.
while IFS= read -r -d '' list; do
  if ! grep -qF -- "$qemu -L $ld_prefix " "$list"; then
    exe=${list%\[*}
    log "relisting $(basename "$exe") (its test list names another emulator)"
    rm -f "$list" "$exe"
  fi
done < <(find "$build/tests" -name '*_tests.cmake' -print0 2>/dev/null)
cmake --build "$build" --target knobfusion "${test_targets[@]}" -j"$jobs"
aarch64-linux-gnu-readelf -h "$build/knobfusion" | grep -q "Machine: *AArch64" ||
  { log "FAIL: $build/knobfusion is not an aarch64 binary" >&2; exit 1; }
t_build=$(elapsed)

run_arm() { "$qemu" -L "$ld_prefix" "$@"; }
info=$(run_arm "$build/knobfusion" info 2>&1) || { echo "$info"; log "FAIL: knobfusion info under qemu" >&2; exit 1; }
# "SIMD target: baseline (Highway NEON); this CPU runs: scalar, baseline (choose with ...)"
targets=$(sed -n 's/.*this CPU runs: \([a-z0-9, ]*\) (choose.*/\1/p' <<<"$info" | tr -d ',')
log "emulated CPU runs SIMD targets: ${targets:-?}"
for t in scalar baseline; do
  grep -qw "$t" <<<"$targets" ||
    { echo "$info"; log "FAIL: SIMD target '$t' not supported under qemu" >&2; exit 1; }
done

passed=0
failed=0
failures=()

# --- 3. unit tests under qemu, once per SIMD target -----------------------------------------
# KF_SIMD sets the target a test starts on. The best target (auto) runs every test; the others
# run all but the parity tests instantiated per target (names ending /scalar, /baseline, ...),
# which select each target themselves and so would only repeat.
# Left out, printed below: SharedPlatform.InlineMinMaxMatchLibm checks kf_host_fmin/fmax (which
# keep x86 glibc's fminf/fmaxf results, so both builds compute alike) against this machine's
# glibc, whose aarch64 fminf/fmaxf are FMINNM/FMAXNM and order -0 below +0, unlike x86's.
known_arm=(SharedPlatform.InlineMinMaxMatchLibm)
exclude_known="^($(IFS='|'; echo "${known_arm[*]}"))\$"
best=${targets##* }
for t in $targets; do
  exclude=$exclude_known
  scope="all tests"
  if [ "$t" != "$best" ]; then
    exclude="$exclude|/(scalar|baseline|avx2|avx512)( |\$)"
    scope="all but the per-target parity tests (run under $best)"
  fi
  log "unit tests with KF_SIMD=$t: $scope; left out: ${known_arm[*]}"
  out=$build/ctest_$t.log
  set +e
  KF_SIMD=$t ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 900 -E "$exclude" \
    2>&1 | tee "$out"
  rc=${PIPESTATUS[0]}
  set -e
  # "100% tests passed, 0 tests failed out of 215"
  line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$out" | tail -1 || true)
  if [ -z "$line" ]; then
    failed=$((failed + 1)); failures+=("ctest KF_SIMD=$t ran no tests (rc $rc)")
    continue
  fi
  n_fail=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\1/' <<<"$line")
  n_all=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\2/' <<<"$line")
  passed=$((passed + n_all - n_fail)); failed=$((failed + n_fail))
  if [ "$rc" -ne 0 ] || [ "$n_fail" -ne 0 ]; then
    failures+=("ctest KF_SIMD=$t: $n_fail of $n_all failed (rc $rc)")
  fi
done
t_tests=$(elapsed)

# --- 4. fr1/xyz under qemu against the native x86-64 build ---------------------------------
native=build/knobfusion
seq=
[ -x "$native" ] && seq=$("$native" info --data-dir)/tum_fr1_xyz  # KF_DATA_DIR or the default
run_args=(run "$seq" --frames "$frames" --no-mesh --previews 0 --quiet)
if [ ! -x "$native" ]; then
  failed=$((failed + 1)); failures+=("no native $native: run scripts/setup.sh first")
elif [ ! -d "$seq" ]; then
  failed=$((failed + 1)); failures+=("no fr1/xyz at $seq (set KF_DATA_DIR)")
else
  ref=$build/fr1_native
  rm -rf "$ref"
  log "fr1/xyz, $frames frames, native x86-64 ($("$native" info 2>/dev/null | sed -n 's/^SIMD target: \([^;]*\);.*/\1/p'))"
  "$native" "${run_args[@]}" --out "$ref" >/dev/null
  # The best target only: the parity tests above already hold every target to the scalar bits.
  for t in $best; do
    dir=$build/fr1_$t
    rm -rf "$dir"
    log "fr1/xyz, $frames frames, aarch64 under qemu, KF_SIMD=$t"
    t0=$(date +%s)
    if ! KF_SIMD=$t run_arm "$build/knobfusion" "${run_args[@]}" --out "$dir" >"$dir.log" 2>&1; then
      cat "$dir.log"
      failed=$((failed + 1)); failures+=("fr1/xyz run under qemu, KF_SIMD=$t, failed")
      continue
    fi
    log "  took $(($(date +%s) - t0)) s"
    if python3 - "$ref/trajectory.txt" "$dir/trajectory.txt" "$tol" "$frames" <<'EOF'; then
import math, sys
ref_path, arm_path, tol, frames = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
def load(path):
    rows = []
    for line in open(path):
        line = line.strip()
        if line and not line.startswith("#"):
            rows.append([float(x) for x in line.split()])
    return rows
ref, arm = load(ref_path), load(arm_path)
if len(ref) != len(arm) or len(ref) == 0:
    sys.exit(f"  FAIL: {len(arm)} poses on aarch64, {len(ref)} native")
if len(ref) < frames:
    print(f"  note: {len(ref)} of {frames} frames have a pose (both builds)")
worst_p = worst_q = 0.0
worst_i = 0
for i, (r, a) in enumerate(zip(ref, arm)):
    if abs(r[0] - a[0]) > 1e-6:
        sys.exit(f"  FAIL: pose {i}: timestamp {a[0]} on aarch64, {r[0]} native")
    dp = math.dist(r[1:4], a[1:4])
    # q and -q are one rotation
    dq = min(math.dist(r[4:8], a[4:8]), math.dist(r[4:8], [-x for x in a[4:8]]))
    if dp > worst_p:
        worst_p, worst_i = dp, i
    worst_q = max(worst_q, dq)
print(f"  {len(ref)} poses; largest position difference {worst_p:.3g} m (pose {worst_i}), "
      f"largest quaternion difference {worst_q:.3g}")
if worst_p > tol:
    sys.exit(f"  FAIL: pose {worst_i} differs by {worst_p:.3g} m > {tol:g} m from the native run")
EOF
      passed=$((passed + 1))
    else
      failed=$((failed + 1))
      failures+=("fr1/xyz KF_SIMD=$t trajectory differs from native x86-64 by more than $tol m")
    fi
  done
fi

total=$(elapsed)
log "times: packages ${t_apt} s, build $((t_build - t_apt)) s, unit tests $((t_tests - t_build)) s, fr1/xyz $((total - t_tests)) s, total ${total} s"
for f in "${failures[@]}"; do log "FAILED: $f" >&2; done
echo "test_aarch64: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
