#!/usr/bin/env bash
# End-to-end speed and accuracy of `knobfusion run` on TUM fr1/xyz (320x240, paper settings):
# RUNS runs of each configuration, alternating, then the median of each figure from the run
# reports. Usage: bench/scripts/e2e_fr1.sh [RUNS] [extra knobfusion run flags...]
# Environment: KF_BINARY (default build/knobfusion), KF_DATA_DIR (default: the build's, `knobfusion info --data-dir`),
# KF_BENCH_CONFIGS ("cpu" and/or "opencl", space-separated; default "cpu"),
# KF_BENCH_FRAMES (0 = all 798).
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-5}
shift || true
kf=${KF_BINARY:-build/knobfusion}
data=$("$kf" info --data-dir)/tum_fr1_xyz  # KF_DATA_DIR or the build's default
frames=${KF_BENCH_FRAMES:-0}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for ((i = 0; i < runs; ++i)); do
  for config in ${KF_BENCH_CONFIGS:-cpu}; do
    "$kf" run "$data" --out "$out/$config-$i" --backend "$config" --frames "$frames" --no-mesh \
      --previews 0 -q "$@" >/dev/null
  done
done
python3 - "$out" <<'PY'
import json, statistics, sys
from pathlib import Path
root = Path(sys.argv[1])
configs = sorted({p.name.rsplit("-", 1)[0] for p in root.iterdir()})
print("| config | runs | fps end to end | frame ms | preprocess | track | allocate | fuse | raycast | combined | ATE (cm) | failures |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for c in configs:
    reports = [json.loads((p / "report.json").read_text()) for p in sorted(root.glob(f"{c}-*"))]
    med = lambda f: statistics.median(f(r) for r in reports)
    def stage(name):
        vals = [r["stages"][name]["median_ms"] for r in reports if name in r["stages"]]
        return f"{statistics.median(vals):.2f}" if vals else "-"
    fps = med(lambda r: r["speed"]["fps_end_to_end"])
    ate = med(lambda r: r["accuracy"]["ate"]["translation"]["rmse_m"]) * 100
    fails = med(lambda r: r["frames"]["tracking_failures"])
    print(f"| {c} | {len(reports)} | {fps:.1f} | {stage('frame')} | {stage('preprocess')} | "
          f"{stage('track')} | {stage('allocate')} | {stage('fuse')} | {stage('raycast')} | "
          f"{stage('combined')} | {ate:.3f} | {fails:g} |")
PY
