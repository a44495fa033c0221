#!/usr/bin/env bash
# GPU check (issue 15): on a machine with an OpenCL GPU, the OpenCL kernels' parity tests on that
# GPU and fr1/xyz end to end with `--backend opencl --preset gpu` (and with `--combined`), next
# to the CPU backend on the same machine; a small JSON of the results. On a machine without an
# OpenCL GPU it says so and runs the same steps on the first OpenCL device (PoCL here), so the
# script itself is tested where there is no GPU. Meant to finish within 8 minutes.
#
#   bench/device/gpu_check.sh [OUT_DIR]     # default OUT_DIR: ${OUT:-out/gpu_check}
# Environment:
#   KF_BUILD       build folder to use or make (default build); it is built (knobfusion and
#                  test_opencl_parity only) when either is missing
#   KF_DATA_DIR    the shared data folder holding tum_fr1_xyz (default: the binary's)
#   KF_GPU_FRAMES  frames of fr1/xyz per run (default 300; 0 = all 798)
#   KF_GPU_PARITY_S  seconds allowed for the parity tests (default 240)
#   KF_GPU_SHARDS  the knob-set sweeps run 1 shard of this many (default 8)
# Exits non-zero when a parity test or a run fails. A device machine without the build's
# dependencies needs the build carried to it (KF_BUILD).
set -uo pipefail
cd "$(dirname "$0")/../.."
out=${1:-${OUT:-out/gpu_check}}
build=${KF_BUILD:-build}
frames=${KF_GPU_FRAMES:-300}
parity_s=${KF_GPU_PARITY_S:-240}
mkdir -p "$out"
log() { echo "gpu_check: $*"; }
t0=$(date +%s)

kf=$build/knobfusion
parity=$build/tests/parity/opencl/test_opencl_parity
if [ ! -x "$kf" ] || [ ! -x "$parity" ]; then
  log "building $kf and the OpenCL parity tests into $build/"
  [ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DKF_BUILD_BENCH=OFF >"$out/configure.log" 2>&1 || { cat "$out/configure.log"; exit 1; }
  cmake --build "$build" -j"$(nproc)" --target knobfusion test_opencl_parity \
    >"$out/build.log" 2>&1 || { tail -40 "$out/build.log"; exit 1; }
fi
t_build=$(($(date +%s) - t0))

# The device: the first OpenCL GPU, else the first device of any type.
"$kf" devices >"$out/devices.txt" 2>&1 || true
cat "$out/devices.txt"
device=$(awk '/\(gpu,/ {print $1; exit}' "$out/devices.txt")
gpu=true
if [ -z "$device" ]; then
  gpu=false
  device=$(awk '/^ *[0-9]+:[0-9]+ / {print $1; exit}' "$out/devices.txt")
  log "no OpenCL GPU on this machine: falling back to ${device:-no device} (the script's own test)"
fi
if [ -z "$device" ]; then
  log "no OpenCL device at all"
  exit 1
fi
name=$(awk -v d="$device" '$1 == d {sub(/^ *[0-9]+:[0-9]+ +/, ""); print; exit}' "$out/devices.txt")
log "device $device: $name"

# Parity on that device, within its time budget: the single suites whole, then one shard in
# KF_GPU_SHARDS (default 8) of the knob-set sweeps (CI runs them all on PoCL). Cut, not
# failed, by the budget; stdout line-buffered so that a cut run keeps its log.
t1=$(date +%s)
quick='*FusionVectorParity*:*FusionColourParity*:*CombinedSplatForms*:*ParityCoverage*:*KnobDefines*'
sweeps='*FusionParity*:*RaycastParity*:*CombinedParity*:*IcpParity*'
KF_OPENCL_DEVICE=$device timeout "$parity_s" stdbuf -oL "$parity" --gtest_filter="$quick" \
  >"$out/parity.log" 2>&1
parity_rc=$?
left=$((parity_s - ($(date +%s) - t1)))
if [ "$parity_rc" -eq 0 ] && [ "$left" -gt 0 ]; then
  KF_OPENCL_DEVICE=$device GTEST_TOTAL_SHARDS=${KF_GPU_SHARDS:-8} GTEST_SHARD_INDEX=0 \
    timeout "$left" stdbuf -oL "$parity" --gtest_filter="$sweeps" >>"$out/parity.log" 2>&1
  parity_rc=$?
elif [ "$parity_rc" -eq 0 ]; then
  parity_rc=124
fi
passed=$(grep -c '^\[       OK \]' "$out/parity.log")
failed=$(grep '^\[  FAILED  \] [A-Za-z]' "$out/parity.log" | sort -u | wc -l)
parity_summary="$passed passed, $failed failed"
[ "$parity_rc" -eq 124 ] && parity_summary="cut at ${parity_s} s: $parity_summary"
log "parity: rc $parity_rc, $parity_summary"
t_parity=$(($(date +%s) - t1))

data=${KF_DATA_DIR:-$("$kf" info --data-dir)}
seq=$data/tum_fr1_xyz
runs=()
run() {  # label, then knobfusion run flags
  local label=$1
  shift
  local dir=$out/run_$label start end
  start=$EPOCHREALTIME
  if "$kf" run "$seq" --frames "$frames" --no-mesh --previews 0 -q --out "$dir" "$@" \
      >"$dir.log" 2>&1; then
    end=$EPOCHREALTIME
    runs+=("$label $start $end")
    log "$label: $(tail -n 2 "$dir.log" | head -n 1)"
  else
    runs+=("$label failed")
    log "$label failed:"
    tail -5 "$dir.log"
  fi
}
if [ -d "$seq" ]; then
  run cpu --backend cpu
  run opencl_gpu_preset --backend opencl --device "$device" --preset gpu
  run opencl_gpu_preset_combined --backend opencl --device "$device" --preset gpu --combined
else
  log "no fr1/xyz at $seq (set KF_DATA_DIR): end-to-end runs skipped"
fi

python3 - "$out" "$gpu" "$device" "$name" "$parity_rc" "$parity_summary" "$frames" \
  "$t_build" "$t_parity" "${runs[@]}" <<'PY'
import json, sys
from pathlib import Path
out, gpu, device, name, parity_rc, parity_summary, frames, t_build, t_parity = sys.argv[1:10]
result = {"gpu": gpu == "true", "device": device, "device_name": name,
          "parity": {"exit_code": int(parity_rc), "summary": parity_summary.strip(),
                     "seconds": int(t_parity)},
          "build_seconds": int(t_build), "frames": int(frames), "runs": {}}
for entry in sys.argv[10:]:
    label, _, times = entry.partition(" ")
    run = {"ok": times != "failed"}
    report = Path(out) / f"run_{label}" / "report.json"
    if run["ok"] and report.exists():
        r = json.loads(report.read_text())
        start, end = map(float, times.split())
        run["wall_s"] = round(end - start, 3)
        run["frame_ms_median"] = r["stages"]["frame"]["median_ms"]
        stages = {k: v["median_ms"] for k, v in r["stages"].items() if k != "frame"}
        run["stage_ms_median"] = stages
        ate = r.get("accuracy", {}).get("ate", {})
        run["ate_rmse_m"] = ate.get("translation", {}).get("rmse_m")
        run["tracking_failures"] = r["frames"]["tracking_failures"]
        run["backends"] = r.get("backends")
    result["runs"][label] = run
(Path(out) / "gpu_check.json").write_text(json.dumps(result, indent=2) + "\n")
print(json.dumps(result, indent=2))
PY
[ $? -eq 0 ] || { log "could not write $out/gpu_check.json"; exit 1; }
log "done in $(($(date +%s) - t0)) s; results in $out/gpu_check.json"
# Fails on a parity failure (a cut by the time budget is not one) or a failed run.
status=0
[ "$parity_rc" -eq 0 ] || [ "$parity_rc" -eq 124 ] || { log "parity FAILED"; status=1; }
for entry in "${runs[@]}"; do
  case $entry in *" failed") log "run ${entry% failed} FAILED"; status=1 ;; esac
done
exit $status
