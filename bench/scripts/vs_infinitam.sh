#!/usr/bin/env bash
# knobfusion against InfiniTAM v2 on the same machine, whole processes, interleaved: each round
# runs InfiniTAM v2 once, then `knobfusion run` once per SIMD target; the ratio of each target
# is taken within its round (knobfusion wall / InfiniTAM wall), so drift of the machine's speed
# between rounds cancels. Prints one table row per target: median wall, median ratio and its
# min-max over the rounds, speed-up (1 / ratio), ATE and tracking failures.
#
# Usage: bench/scripts/vs_infinitam.sh ITM_CLI [ROUNDS]
#   ITM_CLI: InfiniTAM_cli built by ../shared/tools/peers/build-infinitam (never shipped here).
# Environment: KF_BINARY (default build/knobfusion), KF_DATA_DIR (default: the build's, `knobfusion info --data-dir`),
#   KF_BENCH_TARGETS (default "auto avx2 baseline"), KF_BENCH_FRAMES (default 0 = all 798).
set -euo pipefail
cd "$(dirname "$0")/../.."
itm=${1:?usage: vs_infinitam.sh ITM_CLI [ROUNDS]}
rounds=${2:-3}
kf=${KF_BINARY:-build/knobfusion}
data=$(realpath "$("$kf" info --data-dir)/tum_fr1_xyz")  # KF_DATA_DIR or the build's default
peers=$(realpath ../shared/tools/peers)
frames=${KF_BENCH_FRAMES:-0}
targets=${KF_BENCH_TARGETS:-auto avx2 baseline}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
itm_frames=()
[ "$frames" != 0 ] && itm_frames=(--frames "$frames")

wall() {  # start and end of the command (epoch seconds), its output to $out/log
  local t0=$EPOCHREALTIME
  "$@" >>"$out/log" 2>&1
  echo "$t0 $EPOCHREALTIME"
}

for ((i = 0; i < rounds; ++i)); do
  echo "itm $i $(wall "$peers/run-infinitam" "$itm" "$data" "$out/itm-$i" "${itm_frames[@]}")" >>"$out/walls"
  for t in $targets; do
    echo "$t $i $(wall "$kf" run "$data" --out "$out/$t-$i" --frames "$frames" --no-mesh --previews 0 \
      -q --simd "$t")" >>"$out/walls"
  done
done
python3 - "$out" "$data" $targets <<'PY'
import json, statistics, subprocess, sys
from pathlib import Path
root, data, targets = Path(sys.argv[1]), sys.argv[2], sys.argv[3:]
walls = {}
for line in (root / "walls").read_text().split("\n"):
    if line:
        name, i, t0, t1 = line.split()
        walls[(name, int(i))] = float(t1) - float(t0)
rounds = sorted({i for _, i in walls})
itm = [walls[("itm", i)] for i in rounds]
print(f"InfiniTAM v2: {len(rounds)} runs, wall median {statistics.median(itm):.2f} s "
      f"(min {min(itm):.2f}, max {max(itm):.2f})")
print("| knobfusion --simd | target that ran | wall median s | ratio kf/ITM median (min-max) | speed-up | ATE cm | failures |")
print("|---|---|---|---|---|---|---|")
for t in targets:
    w = [walls[(t, i)] for i in rounds]
    ratios = [walls[(t, i)] / walls[("itm", i)] for i in rounds]
    report = json.loads((root / f"{t}-{rounds[-1]}" / "report.json").read_text())
    ate = report["accuracy"]["ate"]["translation"]["rmse_m"] * 100
    r = statistics.median(ratios)
    print(f"| {t} | {report['simd']['description']} | {statistics.median(w):.2f} | {r:.3f} "
          f"({min(ratios):.3f}-{max(ratios):.3f}) | {1 / r:.2f}x | {ate:.3f} | "
          f"{report['frames']['tracking_failures']} |")
PY
